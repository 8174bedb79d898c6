// pmf-server as a child process for the serving scenarios: spawned on a
// free loopback port with its own data dir, waited for until health says
// SERVING, stopped with SIGTERM.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "bench_stats.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "pmf/v1/people_service.grpc.pb.h"

namespace pmf::bench {

namespace fs = std::filesystem;

// A pmf-server child process on a free loopback port.
class ServerProcess {
 public:
  static std::unique_ptr<ServerProcess> Start(const std::string& binary, const std::string& config,
                                              const fs::path& data_dir) {
    fs::remove_all(data_dir);
    fs::create_directories(data_dir);
    const fs::path port_file = data_dir / "port";
    const auto start = Clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      // The server's log would interleave with the table.
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDERR_FILENO);
      ::dup2(null, STDOUT_FILENO);
      std::vector<std::string> args = {binary,   "--listen",    "127.0.0.1:0", "--data-dir",
                                       data_dir, "--port-file", port_file};
      if (!config.empty()) args.insert(args.end(), {"--config", config});
      std::vector<char*> argv;
      for (std::string& arg : args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
    auto server = std::unique_ptr<ServerProcess>(new ServerProcess(pid));
    if (!server->WaitUntilServing(port_file, start)) return nullptr;
    return server;
  }

  ~ServerProcess() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }

  std::shared_ptr<grpc::Channel> NewChannel() const {
    // A channel per client, as separate robots' behaviours would have.
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port_),
                                     grpc::InsecureChannelCredentials(), args);
  }
  double startup_ms() const { return startup_ms_; }

  // [MB] of /proc/<pid>/status: "VmHWM" (peak resident) or "VmRSS".
  double ResidentMb(const std::string& field) const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024;
    }
    return 0;
  }

 private:
  explicit ServerProcess(pid_t pid) : pid_(pid) {}

  bool WaitUntilServing(const fs::path& port_file, Clock::time_point start) {
    const auto deadline = start + std::chrono::seconds(60);
    while (Clock::now() < deadline) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return false;  // it died
      std::ifstream in(port_file);
      if (in >> port_ && port_ > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    auto health = grpc::health::v1::Health::NewStub(NewChannel());
    while (Clock::now() < deadline) {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
      grpc::health::v1::HealthCheckResponse response;
      if (health->Check(&context, {}, &response).ok() &&
          response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
        startup_ms_ = MillisecondsSince(start);
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  pid_t pid_;
  int port_ = 0;
  double startup_ms_ = 0;
};

// One Analyze of `jpeg` into `response`: the client-measured latency [ms],
// nullopt when the call failed.
inline std::optional<double> TimedAnalyze(pmf::v1::PeopleManagement::Stub& stub,
                                          const std::string& jpeg,
                                          pmf::v1::AnalyzeResponse* response) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(jpeg);
  grpc::ClientContext context;
  const auto start = Clock::now();
  if (!stub.Analyze(&context, request, response).ok()) return std::nullopt;
  return MillisecondsSince(start);
}

}  // namespace pmf::bench
