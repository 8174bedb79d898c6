#include "server/inflight_limit.h"

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

namespace pmf::server {
namespace {

using namespace std::chrono_literals;

InflightLimit::Clock::time_point In(std::chrono::milliseconds ms) {
  return InflightLimit::Clock::now() + ms;
}

TEST(InflightLimitTest, RefusesBeyondTheLimitWhenNobodyMayWait) {
  InflightLimit limit(/*max_inflight=*/2, /*max_waiting=*/0, 1000ms);
  {
    const InflightLimit::Slot first(limit, In(1000ms));
    const InflightLimit::Slot second(limit, In(1000ms));
    const InflightLimit::Slot third(limit, In(1000ms));
    EXPECT_TRUE(first.acquired());
    EXPECT_TRUE(second.acquired());
    EXPECT_FALSE(third.acquired()) << "the queue holds nobody";
    EXPECT_EQ(third.waited_ms(), 0.0);
  }
  const InflightLimit::Slot again(limit, In(1000ms));  // all released
  EXPECT_TRUE(again.acquired());
}

TEST(InflightLimitTest, AWaitingCallGetsTheNextFreeSlot) {
  InflightLimit limit(1, 1, 5000ms);
  auto running = std::make_unique<InflightLimit::Slot>(limit, In(1000ms));
  ASSERT_TRUE(running->acquired());
  std::thread release([&] {
    std::this_thread::sleep_for(50ms);
    running.reset();
  });
  const InflightLimit::Slot waiting(limit, In(5000ms));
  release.join();
  EXPECT_TRUE(waiting.acquired());
  EXPECT_GE(waiting.waited_ms(), 40.0);
}

TEST(InflightLimitTest, AWaitEndsAtTheDeadlineOrTheLimitsWait) {
  InflightLimit limit(1, 4, 30ms);
  const InflightLimit::Slot running(limit, In(1000ms));
  const InflightLimit::Slot by_limit(limit, In(5000ms));  // max_wait 30 ms
  EXPECT_FALSE(by_limit.acquired());
  EXPECT_GE(by_limit.waited_ms(), 25.0);
  EXPECT_LT(by_limit.waited_ms(), 1000.0);
  const InflightLimit::Slot by_deadline(limit, In(5ms));
  EXPECT_FALSE(by_deadline.acquired());
  EXPECT_LT(by_deadline.waited_ms(), 25.0);
}

TEST(InflightLimitTest, WaitsAreObservedAndTheQueueIsCounted) {
  // Buckets: none waited (le 0), under 1 s, longer.
  metrics::Histogram waits({/*le=*/0.0, 1.0});
  InflightLimit limit(/*max_inflight=*/1, /*max_waiting=*/1, 20ms, &waits);
  auto running = std::make_unique<InflightLimit::Slot>(limit, In(1000ms));  // free: waits 0
  EXPECT_EQ(limit.inflight(), 1);
  std::thread queued([&] { const InflightLimit::Slot timed_out(limit, In(1000ms)); });
  while (limit.waiting() == 0) std::this_thread::yield();
  EXPECT_EQ(limit.waiting(), 1);
  // The queue is full: refused at once, never waited, not observed.
  const InflightLimit::Slot refused(limit, In(1000ms));
  EXPECT_FALSE(refused.acquired());
  queued.join();  // gave up after max_wait (20 ms)
  EXPECT_EQ(limit.waiting(), 0);
  running.reset();
  EXPECT_EQ(limit.inflight(), 0);
  const metrics::Histogram::Snapshot seen = waits.Read();
  EXPECT_EQ(seen.bucket_counts, (std::vector<std::uint64_t>{1, 1, 0}))
      << "one slot free at once, one 20 ms wait";
  EXPECT_GE(seen.sum, 0.015);
}

}  // namespace
}  // namespace pmf::server
