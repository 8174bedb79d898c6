// Order statistics of repeated timings; medians because shared machines are noisy.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "pmf/core/clock.h"

namespace pmf::bench {

using Clock = std::chrono::steady_clock;
using core::MillisecondsSince;

// Runs `stage` once and returns its wall time [ms].
template <typename Stage>
double Time(Stage&& stage) {
  const auto start = Clock::now();
  stage();
  return MillisecondsSince(start);
}

struct Summary {
  int count = 0;
  double median = 0;  // [ms]
  double p10 = 0;     // [ms]
  double p90 = 0;     // [ms]
  double min = 0;     // [ms]
};

// Nearest-rank percentiles of `samples_ms` (need not be sorted).
Summary Summarise(std::vector<double> samples_ms);

// "name  frames  median  p10  p90  min" in fixed columns.
std::string FormatRow(const std::string& name, const Summary& summary);
std::string FormatHeader();

}  // namespace pmf::bench
