// Picks, before each inference, whether XNNPACK runs on its thread pool or on
// the calling thread alone, from the wall times each has taken lately.
//
// Why: pthreadpool joins its threads after every operator. When another
// process holds a core, each of MoveNet's ~100 joins waits for the scheduler
// to run the parked worker. Measured on this 2-core machine with vtest.avi
// through `pmf video`: one server alone 18 fps on the pool; two servers at
// once 2.2 fps each on the pool, 13-14 fps each on their callers alone. On an
// idle machine the pool is faster (pose 11.5 vs 13.6 ms median), so neither
// choice is right everywhere and the times decide.
#pragma once

#include <cstdint>

namespace pmf::nn {

class PoolOrCaller {
 public:
  enum class Mode { kPool, kCaller };

  // The mode to run the next inference on.
  Mode Next();
  // The wall time [ms] the inference Next() chose took.
  void Record(Mode mode, double elapsed_ms);

  // Whether `mode`, as Next() returned it, is a probe of the mode not in use.
  bool IsProbe(Mode mode) const { return Measured(pool_) && Measured(caller_) && mode != current_; }
  // Ends the probe Next() has begun as lost without running it (the caller
  // found the pool unable to answer: XnnpackGraph pings it first); the next
  // probe waits twice as long, as after a probe that ran and lost. The
  // inference then runs, and is recorded, on the mode in use.
  void SkipProbe();

  // Each mode's time estimate [ms]; 0 until it has one.
  double EstimateMs(Mode mode) const { return Of(mode).estimate_ms; }

  // The first run of a runtime pays for page faults and cold caches: not a
  // measure of either mode.
  static constexpr int kWarmUpRuns = 1;
  // The mode in use is followed by the median of its last runs (the lower
  // of two, until there are three); the other keeps its last probe, so one
  // probe is enough to notice that contention has gone. A median, not a
  // moving average: on the 2-core EPYC about one pool run in 30 took 17-34
  // ms among runs of 5.7 ms (the host away with the other core), and each
  // such run alone lifted the average past the caller's 9.1 ms and moved
  // the pose network there for 16 runs or more (pmf-bench --peers, run by
  // run, 2026-12-25). Two slow runs of three still move it at once.
  static constexpr int kRecentRuns = 3;  // Timing::Push takes the median of exactly these
  // Switch when the mode in use is this much slower than the other's
  // estimate: hysteresis against the pool's 15 % idle-machine edge flickering.
  static constexpr double kSwitchRatio = 1.1;
  // Runs between probes of the other mode, doubled after each probe that
  // does not win (a probe costs slow frames when the machine is busy).
  static constexpr int kFirstProbeInterval = 16;
  static constexpr int kMaxProbeInterval = 512;
  // Runs of a probe; the fastest is its measure. One run alone is at the
  // mercy of a single disturbance: in `pmf-bench --peers` (2026-12-25, idle
  // 2-core EPYC) a pool probe that met another process's spinning threads
  // lost, each lost probe doubled the wait for the next, and the network
  // ran on the caller (10.9 ms median) although the pool took 7.1.
  static constexpr int kProbeRuns = 2;

 private:
  struct Timing {
    int runs = 0;
    double estimate_ms = 0.0;
    double recent_ms[kRecentRuns] = {};  // the mode in use's last runs, oldest first
    int recent = 0;                      // how many of them there are
    void Push(double elapsed_ms);
  };
  Timing& Of(Mode mode) { return mode == Mode::kPool ? pool_ : caller_; }
  const Timing& Of(Mode mode) const { return mode == Mode::kPool ? pool_ : caller_; }
  static Mode Other(Mode mode) { return mode == Mode::kPool ? Mode::kCaller : Mode::kPool; }
  static bool Measured(const Timing& timing) { return timing.runs > kWarmUpRuns; }

  Timing pool_, caller_;
  Mode current_ = Mode::kPool;
  int runs_since_probe_ = 0;
  int probe_interval_ = kFirstProbeInterval;
  int probe_runs_left_ = 0;      // runs of the current probe still to come
  double probe_fastest_ms_ = 0;  // the fastest run of the current probe so far
};

}  // namespace pmf::nn
