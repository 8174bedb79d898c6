// One time series each: a counter, a gauge, a histogram. Every update is one
// or two relaxed atomic operations and takes no lock, so the calls that
// update them (every RPC, every analysed frame) never wait for a scrape or
// for each other. A scrape reads the atomics one by one: a histogram read
// while a frame is observed may show its bucket a moment before its sum,
// which Prometheus' own client libraries allow too.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace pmf::metrics {

// Only goes up (Prometheus counter): events since the process started.
class Counter {
 public:
  void Increment(std::uint64_t by = 1) { value_.fetch_add(by, std::memory_order_relaxed); }
  std::uint64_t value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

// A value that goes up and down (Prometheus gauge).
class Gauge {
 public:
  void Set(double value) { value_.store(value, std::memory_order_relaxed); }
  void Add(double by) { value_.fetch_add(by, std::memory_order_relaxed); }
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0};
};

// Observations counted into buckets by upper bound (Prometheus histogram):
// bucket i counts the observations v with bounds[i-1] < v <= bounds[i]; one
// more bucket holds those above the last bound (+Inf). Rendering makes them
// cumulative, as the format wants.
class Histogram {
 public:
  // `upper_bounds`: strictly increasing, finite.
  explicit Histogram(std::vector<double> upper_bounds);

  // NaN is ignored (it would make the sum NaN for good).
  void Observe(double value);

  // What a scrape reads: per-bucket (not cumulative) counts, the last one
  // for +Inf; their total is the count.
  struct Snapshot {
    std::vector<std::uint64_t> bucket_counts;
    double sum = 0;
  };
  Snapshot Read() const;
  const std::vector<double>& upper_bounds() const { return upper_bounds_; }

 private:
  const std::vector<double> upper_bounds_;
  const std::unique_ptr<std::atomic<std::uint64_t>[]> buckets_;  // upper_bounds_.size() + 1
  std::atomic<double> sum_{0};
};

}  // namespace pmf::metrics
