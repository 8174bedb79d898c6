// Elapsed wall time on the steady clock, as the stage timings report it.
#pragma once

#include <chrono>

namespace pmf::core {

// [ms] from `start` to now, with the clock's full resolution (a stage of a
// few hundred microseconds still shows).
inline double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace pmf::core
