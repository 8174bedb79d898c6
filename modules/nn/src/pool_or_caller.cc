#include "pmf/nn/pool_or_caller.h"

#include <algorithm>

namespace pmf::nn {

void PoolOrCaller::Timing::Push(double elapsed_ms) {
  if (recent == kRecentRuns) {
    std::copy(recent_ms + 1, recent_ms + kRecentRuns, recent_ms);
    --recent;
  }
  recent_ms[recent++] = elapsed_ms;
  // The median of three, or the lower of two (one slow run is not enough).
  if (recent == 1) {
    estimate_ms = recent_ms[0];
  } else if (recent == 2) {
    estimate_ms = std::min(recent_ms[0], recent_ms[1]);
  } else {
    estimate_ms = std::max(std::min(recent_ms[0], recent_ms[1]),
                           std::min(std::max(recent_ms[0], recent_ms[1]), recent_ms[2]));
  }
}

PoolOrCaller::Mode PoolOrCaller::Next() {
  // Both modes are measured before any comparison: the pool first.
  if (!Measured(pool_)) return Mode::kPool;
  if (!Measured(caller_)) return Mode::kCaller;
  const Mode other = Other(current_);
  if (Of(current_).estimate_ms > kSwitchRatio * Of(other).estimate_ms) {
    current_ = other;
    Of(current_).recent = 0;  // its runs from before are no measure now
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
  if (mode != current_) timing.recent = 0;  // measuring the other: its first measure alone
  timing.Push(elapsed_ms);
}

}  // namespace pmf::nn
