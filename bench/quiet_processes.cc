#include "quiet_processes.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <thread>

namespace pmf::bench {

long long ProcessCpuNs(pid_t pid, pid_t except_tid) {
  namespace fs = std::filesystem;
  long long total = 0;
  std::error_code error;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", error)) {
    if (except_tid != 0 && task.path().filename() == std::to_string(except_tid)) continue;
    std::ifstream schedstat(task.path() / "schedstat");
    long long on_cpu_ns = 0;  // first field: time spent on a CPU [ns]
    if (schedstat >> on_cpu_ns) total += on_cpu_ns;
  }
  return total;
}

double WaitUntilQuiet(const std::vector<pid_t>& pids) {
  using Clock = std::chrono::steady_clock;
  const pid_t self = ::getpid();
  const pid_t caller = ::gettid();
  auto cpu_ns = [&] {
    long long sum = 0;
    for (const pid_t pid : pids) sum += ProcessCpuNs(pid, pid == self ? caller : 0);
    return sum;
  };
  const auto start = Clock::now();
  const auto poll = std::chrono::duration<double, std::milli>(kQuietPollMs);
  long long before = cpu_ns();
  while (std::chrono::duration<double, std::milli>(Clock::now() - start).count() <
         kQuietTimeoutMs) {
    const auto poll_start = Clock::now();
    std::this_thread::sleep_for(poll);
    const long long after = cpu_ns();
    const double polled_ns =
        std::chrono::duration<double, std::nano>(Clock::now() - poll_start).count();
    if (static_cast<double>(after - before) < kQuietShare * polled_ns) break;
    before = after;
  }
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace pmf::bench
