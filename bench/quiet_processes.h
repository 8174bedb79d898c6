// Waits, before a timed block of pmf-bench --peers, until the threads of the
// other side have stopped using the CPU (bench/peers.cc).
//
// Why: onnxruntime's intra-op threads spin-wait for work after a session.run.
// Measured 2026-12-25 on the 2-core EPYC: after a block of 20 runs the Node.js
// child (2 threads, spinning) went on burning 19-26 ms of CPU over the next
// 30-50 ms. pmf's block started at once beside it, so its first pool runs met
// a core already taken, each of the network's ~100 per-operator joins waited
// for the scheduler (pool runs of 16-700 ms), and nn::PoolOrCaller moved the
// block to the caller alone: what was timed was the previous block's
// leftovers, not either runtime. Both sides get the same wait.
#pragma once

#include <sys/types.h>

#include <vector>

namespace pmf::bench {

// Nanoseconds the threads of process `pid` have run on a CPU
// (/proc/<pid>/task/*/schedstat), leaving out thread `except_tid` (0: none).
long long ProcessCpuNs(pid_t pid, pid_t except_tid);

// Polls every kQuietPollMs until, over one poll, all of `pids` together ran
// less than kQuietShare of one core (the calling thread not counted), or
// kQuietTimeoutMs has passed. Returns the time waited [ms].
double WaitUntilQuiet(const std::vector<pid_t>& pids);

// A poll of 5 ms is longer than a spinning thread's check interval and short
// against a 20-run block (~150-200 ms); 5 % of a core leaves room for Node's
// and the kernel's bookkeeping; after 1 s something else holds the CPU and
// waiting longer would not help.
inline constexpr double kQuietPollMs = 5.0;
inline constexpr double kQuietShare = 0.05;
inline constexpr double kQuietTimeoutMs = 1000.0;

}  // namespace pmf::bench
