// Caps how many requests hold a decoded image at once, with a bounded queue
// in front. A decoded frame can be ~120 MB (a 38 KB PNG decompresses to
// 6000x6600 BGR) and all of them share the machine's cores, so without a cap
// memory grows with the number of clients. A request beyond the cap waits
// (at most `max_wait` and the client's deadline) while fewer than
// `max_waiting` others wait; otherwise, or when its wait runs out, it is
// refused (RESOURCE_EXHAUSTED) and the client backs off. A short burst from
// a few streams is absorbed instead of ending their calls.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "pmf/metrics/metric.h"

namespace pmf::server {

class InflightLimit {
 public:
  using Clock = std::chrono::steady_clock;

  // `waits` (may be null) observes, in seconds, how long each request that
  // got past a full queue's check waited (0 when a slot was free).
  InflightLimit(int max_inflight, int max_waiting, std::chrono::milliseconds max_wait,
                metrics::Histogram* waits = nullptr)
      : max_inflight_(max_inflight),
        max_waiting_(max_waiting),
        max_wait_(max_wait),
        waits_(waits) {}

  // Held while a request is in flight; `acquired()` is false when the
  // request should be refused.
  class Slot {
   public:
    // Waits until `deadline` at the latest (and never longer than max_wait).
    Slot(InflightLimit& limit, Clock::time_point deadline) : limit_(limit) {
      const bool queued = Acquire(deadline);
      if (queued && limit_.waits_ != nullptr) {
        limit_.waits_->Observe(std::chrono::duration<double>(waited_).count());
      }
    }
    ~Slot() {
      if (!acquired_) return;
      {
        const std::lock_guard<std::mutex> lock(limit_.mutex_);
        --limit_.inflight_;
      }
      limit_.freed_.notify_one();
    }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;

    bool acquired() const { return acquired_; }
    // [ms] spent in the queue (0 when a slot was free at once).
    double waited_ms() const { return std::chrono::duration<double, std::milli>(waited_).count(); }

   private:
    // Sets acquired_ and waited_; false when the queue was full (no wait).
    bool Acquire(Clock::time_point deadline) {
      const auto start = Clock::now();
      std::unique_lock<std::mutex> lock(limit_.mutex_);
      if (limit_.inflight_ >= limit_.max_inflight_) {
        if (limit_.waiting_ >= limit_.max_waiting_) return false;  // the queue is full
        ++limit_.waiting_;
        limit_.freed_.wait_until(lock, std::min(deadline, start + limit_.max_wait_),
                                 [&] { return limit_.inflight_ < limit_.max_inflight_; });
        --limit_.waiting_;
        waited_ = Clock::now() - start;
        if (limit_.inflight_ >= limit_.max_inflight_) return true;  // waited in vain
      }
      ++limit_.inflight_;
      acquired_ = true;
      return true;
    }

    InflightLimit& limit_;
    bool acquired_ = false;
    Clock::duration waited_{};
  };

  int max_inflight() const { return max_inflight_; }
  int max_waiting() const { return max_waiting_; }
  std::chrono::milliseconds max_wait() const { return max_wait_; }
  // Requests holding a slot, and waiting for one, now.
  int inflight() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return inflight_;
  }
  int waiting() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return waiting_;
  }

 private:
  const int max_inflight_;
  const int max_waiting_;
  const std::chrono::milliseconds max_wait_;
  metrics::Histogram* const waits_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  int inflight_ = 0;
  int waiting_ = 0;
};

}  // namespace pmf::server
