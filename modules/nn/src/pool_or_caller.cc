#include "pmf/nn/pool_or_caller.h"

#include <algorithm>

namespace pmf::nn {

PoolOrCaller::Mode PoolOrCaller::Next() {
  // Both modes are measured before any comparison: the pool first.
  if (!Measured(pool_)) return Mode::kPool;
  if (!Measured(caller_)) return Mode::kCaller;
  const Mode other = Other(current_);
  if (Of(current_).estimate_ms > kSwitchRatio * Of(other).estimate_ms) {
    current_ = other;
    runs_since_probe_ = 0;
    probe_interval_ = kFirstProbeInterval;
    return current_;
  }
  if (probe_runs_left_ > 0) return other;
  if (runs_since_probe_ >= probe_interval_) {
    runs_since_probe_ = 0;
    probe_runs_left_ = kProbeRuns;
    probe_fastest_ms_ = 0;
    return other;
  }
  ++runs_since_probe_;
  return current_;
}

void PoolOrCaller::SkipProbe() {
  probe_runs_left_ = 0;
  probe_fastest_ms_ = 0;
  runs_since_probe_ = 0;
  probe_interval_ = std::min(2 * probe_interval_, kMaxProbeInterval);
}

void PoolOrCaller::Record(Mode mode, double elapsed_ms) {
  Timing& timing = Of(mode);
  ++timing.runs;
  if (timing.runs <= kWarmUpRuns) return;
  const bool probe = Measured(pool_) && Measured(caller_) && mode != current_;
  if (probe) {
    // The fastest of the probe's runs, taken as it is once they are all in.
    probe_fastest_ms_ =
        probe_fastest_ms_ > 0 ? std::min(probe_fastest_ms_, elapsed_ms) : elapsed_ms;
    if (probe_runs_left_ > 0) --probe_runs_left_;
    if (probe_runs_left_ > 0) return;
    timing.estimate_ms = probe_fastest_ms_;
    // A probe that leaves the mode in use ahead waits longer next time; one
    // that wins makes Next() switch.
    if (Of(current_).estimate_ms <= kSwitchRatio * probe_fastest_ms_) {
      probe_interval_ = std::min(2 * probe_interval_, kMaxProbeInterval);
    }
    return;
  }
  if (timing.runs == kWarmUpRuns + 1 || mode != current_) {
    timing.estimate_ms = elapsed_ms;  // the first measure: taken as it is
  } else {
    timing.estimate_ms += kNewestWeight * (elapsed_ms - timing.estimate_ms);
  }
}

}  // namespace pmf::nn
