#include "postgres_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace pmf::store::testing {
namespace {

constexpr const char* kDefaultBin = "/usr/lib/postgresql/15/bin";
// [s] how long pg_ctl waits for the server to start or stop; a loaded 2-core
// machine starts a fresh cluster in ~1 s.
constexpr const char* kPgCtlTimeoutS = "60";
// Characters of the command log quoted in an error.
constexpr std::size_t kLogTail = 2000;

// A loopback port nobody listens on now (the kernel's pick for port 0).
core::StatusOr<int> FreeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError(absl::StrCat("socket: ", std::strerror(errno)));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  const int saved = errno;
  ::close(fd);
  if (!ok)
    return absl::InternalError(absl::StrCat("no free loopback port: ", std::strerror(saved)));
  return static_cast<int>(ntohs(address.sin_port));
}

std::string Tail(const std::filesystem::path& file) {
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.size() > kLogTail ? text.substr(text.size() - kLogTail) : text;
}

}  // namespace

core::StatusOr<PostgresServer> PostgresServer::Start() {
  const char* env_bin = std::getenv("PMF_PG_BIN");
  const std::filesystem::path bin = env_bin != nullptr && *env_bin != '\0' ? env_bin : kDefaultBin;
  if (!std::filesystem::exists(bin / "initdb") || !std::filesystem::exists(bin / "pg_ctl")) {
    return absl::FailedPreconditionError(
        absl::StrCat("PostgreSQL binaries not found in ", bin.string(),
                     " (set PMF_PG_BIN, or run scripts/setup, which installs postgresql-15)"));
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "pmf-pg-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    return absl::InternalError(absl::StrCat("mkdtemp: ", std::strerror(errno)));
  }
  const bool as_root = ::geteuid() == 0;
  if (as_root) {
    const passwd* postgres = ::getpwnam("postgres");
    if (postgres == nullptr || ::chown(pattern.c_str(), postgres->pw_uid, postgres->pw_gid) != 0) {
      std::filesystem::remove_all(pattern);
      return absl::FailedPreconditionError(
          "running as root needs the `postgres` user (Debian's postgresql-15 creates it) to own "
          "the test cluster");
    }
  }
  PMF_ASSIGN_OR_RETURN(const int port, FreeLoopbackPort());
  PostgresServer server(pattern, bin, port, as_root);
  PMF_RETURN_IF_ERROR(server.InitDb());
  PMF_RETURN_IF_ERROR(server.StartServer());
  return server;
}

PostgresServer::PostgresServer(PostgresServer&& other) noexcept
    : folder_(std::exchange(other.folder_, {})),
      bin_(std::move(other.bin_)),
      port_(other.port_),
      as_root_(other.as_root_),
      running_(std::exchange(other.running_, false)) {}

PostgresServer::~PostgresServer() {
  if (folder_.empty()) return;  // moved from
  if (running_) (void)Stop();
  std::error_code ignored;
  std::filesystem::remove_all(folder_, ignored);
}

core::Status PostgresServer::InitDb() {
  // Trust for role pmf: the server listens on 127.0.0.1 and on a socket in a
  // folder only its owner can enter. --no-sync: a test cluster needs no
  // fsync of its template files (the server itself keeps fsync on).
  return Run({"initdb", "-D", (folder_ / "data").string(), "-U", "pmf", "-A", "trust", "-E", "UTF8",
              "--locale=C", "--no-sync", "--no-instructions"});
}

core::Status PostgresServer::StartServer() {
  PMF_RETURN_IF_ERROR(
      Run({"pg_ctl", "-D", (folder_ / "data").string(), "-l", (folder_ / "server.log").string(),
           "-w", "-t", kPgCtlTimeoutS, "-o",
           absl::StrCat("-c listen_addresses=127.0.0.1 -p ", port_, " -k ", folder_.string()),
           "start"}));
  running_ = true;
  return absl::OkStatus();
}

core::Status PostgresServer::Stop() {
  if (!running_) return absl::OkStatus();
  PMF_RETURN_IF_ERROR(Run({"pg_ctl", "-D", (folder_ / "data").string(), "-m", "fast", "-w", "-t",
                           kPgCtlTimeoutS, "stop"}));
  running_ = false;
  return absl::OkStatus();
}

core::Status PostgresServer::Restart() {
  if (running_) return absl::FailedPreconditionError("the test PostgreSQL server is running");
  return StartServer();
}

std::string PostgresServer::ConnectionString() const {
  return absl::StrCat("host=127.0.0.1 port=", port_, " user=pmf dbname=postgres connect_timeout=5");
}

core::Status PostgresServer::Run(std::vector<std::string> argv) const {
  const std::string name = argv[0];
  argv[0] = (bin_ / name).string();
  if (as_root_) argv.insert(argv.begin(), {"runuser", "-u", "postgres", "--"});
  const std::filesystem::path log = folder_ / "commands.log";
  std::vector<char*> args;
  for (std::string& arg : argv) args.push_back(arg.data());
  args.push_back(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    // Out of the test folder's way: postgres must not hold the caller's cwd.
    (void)::chdir(folder_.c_str());
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) return absl::InternalError(absl::StrCat("waitpid: ", std::strerror(errno)));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  return absl::InternalError(absl::StrCat(name, " failed (", absl::StrJoin(argv, " "), "), status ",
                                          status, "; log:\n", Tail(log), "\nserver log:\n",
                                          Tail(folder_ / "server.log")));
}

}  // namespace pmf::store::testing
