#include "postgres_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace pmf::store::testing {
namespace {

constexpr const char* kDefaultBin = "/usr/lib/postgresql/15/bin";
// How long a start or a stop may take; a loaded 2-core machine starts a
// fresh cluster in ~1 s.
constexpr auto kServerTimeout = std::chrono::seconds(60);
// Characters of the command log quoted in an error.
constexpr std::size_t kLogTail = 2000;
constexpr const char* kFolderPrefix = "pmf-pg-";
// [ms] How often a wait for the server (ready, stopped) looks again.
constexpr auto kPollInterval = std::chrono::milliseconds(10);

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

// Field 22 of /proc/<pid>/stat: the process's start time [clock ticks since
// boot]; with the pid it names one process even after the pid is reused.
std::string StartTime(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t after_name = stat.rfind(')');  // the name may hold spaces
  if (after_name == std::string::npos) return "";
  std::istringstream fields(stat.substr(after_name + 2));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i) {
  }
  return field;
}

// Running, not a zombie (a dead process whose parent has not reaped it).
bool Running(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t after_name = stat.rfind(')');
  return after_name != std::string::npos && after_name + 2 < stat.size() &&
         stat[after_name + 2] != 'Z' && stat[after_name + 2] != 'X';
}

bool Alive(pid_t pid, const std::string& start_time) {
  return pid > 0 && Running(pid) && StartTime(pid) == start_time;
}

// The first line of a file, "" when it is missing.
std::string FirstLine(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

// A folder of a killed test: SIGQUIT to its postmaster (PostgreSQL's
// immediate shutdown; its backends follow), then the folder goes. Folders
// without an owner file (being created now, or not ours) are left alone.
void RemoveIfStale(const std::filesystem::path& folder) {
  std::istringstream owner(FirstLine(folder / "owner"));
  pid_t pid = 0;
  std::string start_time;
  if (!(owner >> pid >> start_time) || Alive(pid, start_time)) return;
  const pid_t postmaster = std::atoi(FirstLine(folder / "data" / "postmaster.pid").c_str());
  if (postmaster > 0) {
    std::ifstream cmdline("/proc/" + std::to_string(postmaster) + "/cmdline");
    const std::string command((std::istreambuf_iterator<char>(cmdline)),
                              std::istreambuf_iterator<char>());
    if (command.find(folder.string()) != std::string::npos && ::kill(postmaster, SIGQUIT) == 0) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (Running(postmaster) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(kPollInterval);
      }
    }
  }
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
}

void RemoveStaleFolders() {
  std::error_code error;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path(), error)) {
    if (entry.path().filename().string().starts_with(kFolderPrefix)) RemoveIfStale(entry.path());
  }
}

}  // namespace

core::StatusOr<PostgresServer> PostgresServer::Start() {
  const char* env_bin = std::getenv("PMF_PG_BIN");
  const std::filesystem::path bin = env_bin != nullptr && *env_bin != '\0' ? env_bin : kDefaultBin;
  if (!std::filesystem::exists(bin / "initdb") || !std::filesystem::exists(bin / "postgres")) {
    return absl::FailedPreconditionError(
        absl::StrCat("PostgreSQL binaries not found in ", bin.string(),
                     " (set PMF_PG_BIN, or run scripts/setup, which installs postgresql-15)"));
  }
  RemoveStaleFolders();
  std::string pattern =
      (std::filesystem::temp_directory_path() / absl::StrCat(kFolderPrefix, "XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    return absl::InternalError(absl::StrCat("mkdtemp: ", std::strerror(errno)));
  }
  {
    std::ofstream owner(std::filesystem::path(pattern) / "owner");
    owner << ::getpid() << " " << StartTime(::getpid()) << "\n";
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
      running_(std::exchange(other.running_, false)),
      postmaster_(std::exchange(other.postmaster_, 0)) {}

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
  const std::string postgres = (bin_ / "postgres").string();
  const std::string data = (folder_ / "data").string();
  const std::string port = std::to_string(port_);
  std::vector<const char*> args = {
      postgres.c_str(), "-D", data.c_str(),    "-c",   "listen_addresses=127.0.0.1", "-p",
      port.c_str(),     "-k", folder_.c_str(), nullptr};
  const passwd* user = as_root_ ? ::getpwnam("postgres") : nullptr;
  if (as_root_ && user == nullptr) return absl::FailedPreconditionError("no `postgres` user");
  const std::string log = (folder_ / "server.log").string();
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child < 0) return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  if (child == 0) {
    // As postgres when root (postgres refuses root); the death signal is set
    // after the uid change, which would clear it.
    if (user != nullptr && (::setgroups(0, nullptr) != 0 || ::setgid(user->pw_gid) != 0 ||
                            ::setuid(user->pw_uid) != 0)) {
      ::_exit(126);
    }
    ::prctl(PR_SET_PDEATHSIG, SIGQUIT);
    if (::getppid() != parent) ::_exit(125);  // the test died before prctl
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    (void)::chdir(folder_.c_str());
    ::execv(args[0], const_cast<char* const*>(args.data()));
    ::_exit(127);
  }
  postmaster_ = child;
  running_ = true;
  const core::Status ready = WaitUntilReady();
  if (!ready.ok()) (void)Stop();
  return ready;
}

core::Status PostgresServer::WaitUntilReady() {
  // postmaster.pid's 8th line is the server's status; "ready" once it
  // accepts connections (what pg_ctl -w waits for).
  const auto deadline = std::chrono::steady_clock::now() + kServerTimeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(postmaster_, &status, WNOHANG) == postmaster_) {
      running_ = false;
      postmaster_ = 0;
      return absl::InternalError(absl::StrCat("postgres exited at start, status ", status,
                                              "; server log:\n", Tail(folder_ / "server.log")));
    }
    std::ifstream pid_file(folder_ / "data" / "postmaster.pid");
    std::string line;
    for (int i = 0; i < 8 && std::getline(pid_file, line); ++i) {
    }
    if (line.starts_with("ready") &&
        FirstLine(folder_ / "data" / "postmaster.pid") == std::to_string(postmaster_)) {
      return absl::OkStatus();
    }
    std::this_thread::sleep_for(kPollInterval);
  }
  return absl::DeadlineExceededError(absl::StrCat("postgres not ready within ",
                                                  kServerTimeout.count(), " s; server log:\n",
                                                  Tail(folder_ / "server.log")));
}

core::Status PostgresServer::Stop() {
  if (!running_) return absl::OkStatus();
  // SIGINT: fast shutdown (sessions cut, committed data checkpointed).
  ::kill(postmaster_, SIGINT);
  const auto deadline = std::chrono::steady_clock::now() + kServerTimeout;
  int status = 0;
  while (::waitpid(postmaster_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(postmaster_, SIGQUIT);
      ::waitpid(postmaster_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(kPollInterval);
  }
  running_ = false;
  postmaster_ = 0;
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
