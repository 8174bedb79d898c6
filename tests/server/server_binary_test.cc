// pmf-server as a process: flags, --port-file, data dir creation, and a clean
// exit (status 0) on SIGTERM and SIGINT. Runs without the pose model.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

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

TEST_F(ServerBinaryTest, UnknownFlagExitsWithUsageError) {
  pid_ = Spawn(PMF_SERVER_BINARY, {"--no-such-flag", "1"});
  EXPECT_EQ(Exit(15s), std::optional<int>(2));
}

}  // namespace
}  // namespace pmf::server::testing
