// Test helpers: pmf-server as a child process (fork + exec of the real
// binary), for tests that signal it (SIGTERM, SIGINT, SIGKILL).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace pmf::server::testing {

using namespace std::chrono_literals;

// Starts `binary_path` (tests get pmf-server's as PMF_SERVER_BINARY) with
// `args`; returns its pid.
inline pid_t Spawn(const std::string& binary_path, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string binary = binary_path;
  argv.push_back(binary.data());
  std::vector<std::string> copies = args;
  for (std::string& arg : copies) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// Exit status of `pid`, or nullopt if it is still running after `timeout`.
inline std::optional<int> WaitForExit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(20ms);
  }
  return std::nullopt;
}

inline std::optional<int> ReadPort(const std::filesystem::path& file,
                                   std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(file);
    int port = 0;
    if (in >> port && port > 0) return port;
    std::this_thread::sleep_for(20ms);
  }
  return std::nullopt;
}

}  // namespace pmf::server::testing
