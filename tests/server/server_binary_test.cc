// pmf-server as a process: flags, --port-file, data dir creation, and a clean
// exit (status 0) on SIGTERM and SIGINT. Runs without the pose model.
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using namespace std::chrono_literals;

class ServerBinaryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDataDir();
    std::filesystem::create_directories(dir_);
    config_ = dir_ / "config.json";
    // No model: the server must still start, serve health and stop cleanly.
    std::ofstream(config_) << R"({"pose": {"model_path": "/nonexistent/movenet.onnx"}})";
  }
  void TearDown() override {
    if (pid_ > 0) {  // still running: the test failed before stopping it
      kill(pid_, SIGKILL);
      Exit(5s);
    }
    std::filesystem::remove_all(dir_);
  }

  // Exit status of the child, or nullopt if it still runs after `timeout`.
  std::optional<int> Exit(std::chrono::milliseconds timeout) {
    const std::optional<int> status = WaitForExit(pid_, timeout);
    if (status) pid_ = -1;  // reaped: the pid may be reused, never signal it again
    return status;
  }

  // Starts the server on a free port; returns that port.
  int StartServing() {
    pid_ = Spawn(PMF_SERVER_BINARY,
                 {"--listen", "127.0.0.1:0", "--data-dir", (dir_ / "data").string(), "--config",
                  config_.string(), "--port-file=" + (dir_ / "port").string()});
    const std::optional<int> port = ReadPort(dir_ / "port", 30s);
    EXPECT_TRUE(port.has_value()) << "no port file within 30 s";
    return port.value_or(0);
  }

  std::filesystem::path dir_;
  std::filesystem::path config_;
  pid_t pid_ = -1;
};

grpc::health::v1::HealthCheckResponse::ServingStatus CheckHealth(int port) {
  auto stub = grpc::health::v1::Health::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 10s);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, {}, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return response.status();
}

TEST_F(ServerBinaryTest, ServesOnThePortItWritesAndStopsCleanlyOnSigterm) {
  const int port = StartServing();
  ASSERT_GT(port, 0);
  EXPECT_TRUE(std::filesystem::is_directory(dir_ / "data"));
  EXPECT_EQ(CheckHealth(port), grpc::health::v1::HealthCheckResponse::SERVING);
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(Exit(15s), std::optional<int>(0));
}

TEST_F(ServerBinaryTest, StopsCleanlyOnSigint) {
  ASSERT_GT(StartServing(), 0);
  ASSERT_EQ(kill(pid_, SIGINT), 0);
  EXPECT_EQ(Exit(15s), std::optional<int>(0));
}

TEST_F(ServerBinaryTest, BadConfigFileExitsWithUsageError) {
  std::ofstream(config_) << R"({"limits": {"max_sidee": 1}})";
  pid_ = Spawn(PMF_SERVER_BINARY,
               {"--data-dir", (dir_ / "data").string(), "--config", config_.string()});
  EXPECT_EQ(Exit(15s), std::optional<int>(2));
}

// --print-config's output, fed back with --config, prints the same config;
// the file sets every key, so nothing falls back to a default on the way.
TEST_F(ServerBinaryTest, PrintConfigRoundTripsThroughConfig) {
  std::ofstream(config_) << R"({"posture": {"min_margin": 0.75},
                                "following": {"stereo": {"mode": "hh"}},
                                "access": {"token_file": "token"}})";
  const CliRun first =
      RunProgram(PMF_SERVER_BINARY, {"--print-config", "--config", config_.string()},
                 /*with_stderr=*/false);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("\"min_margin\": 0.75"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("\"mode\": \"hh\""), std::string::npos);
  // Relative files are printed absolute, so the copy may live anywhere.
  EXPECT_NE(first.output.find("\"token_file\": \"" + (dir_ / "token").string() + "\""),
            std::string::npos);
  std::filesystem::create_directories(dir_ / "elsewhere");
  const std::filesystem::path printed = dir_ / "elsewhere" / "printed.json";
  std::ofstream(printed) << first.output;
  const CliRun second =
      RunProgram(PMF_SERVER_BINARY, {"--print-config", "--config", printed.string()},
                 /*with_stderr=*/false);
  ASSERT_EQ(second.exit_code, 0);
  EXPECT_EQ(second.output, first.output);
}

TEST_F(ServerBinaryTest, AnInvalidValueStopsStartUpWithOneLineNamingIt) {
  std::ofstream(config_) << R"({"gestures": {"min_pointing_extension": 1.5}})";
  const CliRun run =
      RunProgram(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir",
                                     (dir_ / "data").string(), "--config", config_.string()});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("gestures.min_pointing_extension = 1.5"), std::string::npos)
      << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "data" / ".lock")) << "it must stop before serving";
}

// Issue 18: gRPC's default SO_REUSEPORT let a second pmf-server serve the
// same port, the kernel splitting the calls between two galleries.
TEST_F(ServerBinaryTest, ASecondServerOnAPortInUseRefusesToStartAndTheFirstServesOn) {
  const int port = StartServing();
  ASSERT_GT(port, 0);
  const std::string address = "127.0.0.1:" + std::to_string(port);
  const auto started = std::chrono::steady_clock::now();
  const CliRun second =
      RunProgram(PMF_SERVER_BINARY, {"--listen", address, "--data-dir",
                                     (dir_ / "other-data").string(), "--config", config_.string()});
  const auto took = std::chrono::steady_clock::now() - started;
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_NE(second.output.find(address + " is already in use"), std::string::npos) << second.output;
  EXPECT_LT(took, 10s) << "refused only after loading the models";
  EXPECT_FALSE(std::filesystem::exists(dir_ / "other-data" / ".lock"));
  EXPECT_EQ(CheckHealth(port), grpc::health::v1::HealthCheckResponse::SERVING);
}

// The other way round: a process that asks for SO_REUSEPORT, as gRPC does,
// cannot bind the port of a running pmf-server and take some of its calls.
TEST_F(ServerBinaryTest, NoOtherSocketCanShareThePortOfARunningServer) {
  const int port = StartServing();
  ASSERT_GT(port, 0);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int on = 1;
  ASSERT_EQ(::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on)), 0);
  ASSERT_EQ(::setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &on, sizeof(on)), 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  const int bound = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  const int error = errno;
  ::close(fd);
  EXPECT_NE(bound, 0) << "a second socket bound the server's port";
  EXPECT_EQ(error, EADDRINUSE);
}

// `pmf-server ARGS` with stdin from /dev/null, as from a script or service.
CliRun RunWithoutTerminal(const std::vector<std::string>& args) {
  return RunProgram(PMF_SERVER_BINARY, args);
}

// `pmf-server ARGS` on a pseudo-terminal, as a person at a shell runs it:
// `typed` is written to it, everything it printed is returned.
CliRun RunOnTerminal(const std::vector<std::string>& args, const std::string& typed) {
  CliRun run;
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return run;
  const std::string terminal = ::ptsname(master);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    const int slave = ::open(terminal.c_str(), O_RDWR);
    ::dup2(slave, 0);
    ::dup2(slave, 1);
    ::dup2(slave, 2);
    std::vector<char*> argv{const_cast<char*>(PMF_SERVER_BINARY)};
    for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    ::execv(PMF_SERVER_BINARY, argv.data());
    ::_exit(127);
  }
  if (::write(master, typed.data(), typed.size()) != static_cast<ssize_t>(typed.size())) return run;
  char chunk[4096];
  ssize_t n;
  // Reads until the child closes the terminal (EIO on Linux once it exits).
  while ((n = ::read(master, chunk, sizeof(chunk))) > 0) run.output.append(chunk, n);
  ::close(master);
  run.exit_code = WaitForExit(pid, 30s).value_or(-1);
  return run;
}

TEST_F(ServerBinaryTest, WipeAsksOnATerminalAndNeedsYesWithoutOne) {
  const std::filesystem::path data = dir_ / "data";
  std::filesystem::create_directories(data);
  std::ofstream(data / "faces.db") << "embeddings";
  const std::vector<std::string> wipe = {"--wipe", "--data-dir", data.string()};

  const CliRun scripted = RunWithoutTerminal(wipe);
  EXPECT_EQ(scripted.exit_code, 1) << scripted.output;
  EXPECT_NE(scripted.output.find("add --yes"), std::string::npos) << scripted.output;
  EXPECT_EQ(std::count(scripted.output.begin(), scripted.output.end(), '\n'), 1) << scripted.output;
  EXPECT_TRUE(std::filesystem::exists(data / "faces.db")) << "refused: nothing erased";

  const CliRun declined = RunOnTerminal(wipe, "n\n");
  EXPECT_EQ(declined.exit_code, 1) << declined.output;
  EXPECT_NE(declined.output.find("[y/N]"), std::string::npos) << declined.output;
  EXPECT_NE(declined.output.find("not wiped"), std::string::npos) << declined.output;
  EXPECT_TRUE(std::filesystem::exists(data / "faces.db")) << "declined: nothing erased";

  const CliRun confirmed = RunOnTerminal(wipe, "y\n");
  EXPECT_EQ(confirmed.exit_code, 0) << confirmed.output;
  EXPECT_NE(confirmed.output.find("1 file erased"), std::string::npos) << confirmed.output;
  EXPECT_FALSE(std::filesystem::exists(data / "faces.db"));

  std::ofstream(data / "faces.db") << "embeddings";
  std::vector<std::string> with_yes = wipe;
  with_yes.push_back("--yes");
  const CliRun forced = RunWithoutTerminal(with_yes);
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_FALSE(std::filesystem::exists(data / "faces.db"));
}

TEST_F(ServerBinaryTest, HelpListsEveryMode) {
  const CliRun help = RunProgram(PMF_SERVER_BINARY, {"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("pmf-server --wipe [--yes] [--data-dir DIR]"), std::string::npos)
      << help.output;
  EXPECT_NE(help.output.find("pmf-server --print-config"), std::string::npos);
  const CliRun stray = RunProgram(PMF_SERVER_BINARY, {"--yes"});
  EXPECT_EQ(stray.exit_code, 2) << stray.output;
  EXPECT_NE(stray.output.find("--yes only applies to --wipe"), std::string::npos);
}

TEST_F(ServerBinaryTest, UnknownFlagExitsWithUsageError) {
  pid_ = Spawn(PMF_SERVER_BINARY, {"--no-such-flag", "1"});
  EXPECT_EQ(Exit(15s), std::optional<int>(2));
}

}  // namespace
}  // namespace pmf::server::testing
