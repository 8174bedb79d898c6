// TurnMemoryBudget (following.max_turn_memory_mb): held memory refuses at
// once with the key named, work waits its turn, and under concurrent calls
// the total never passes the limit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "pmf/following/turn_memory_budget.h"

namespace pmf::following {
namespace {

using ::testing::HasSubstr;
using Clock = TurnMemoryBudget::Clock;

Clock::time_point In(std::chrono::milliseconds wait) { return Clock::now() + wait; }

TEST(TurnMemoryBudgetTest, HeldMemoryOverTheLimitRefusesWorkNamingTheKey) {
  TurnMemoryBudget budget(/*limit_bytes=*/100);
  TurnMemoryBudget::Reservation held_a = budget.Hold();
  TurnMemoryBudget::Reservation held_b = budget.Hold();
  for (TurnMemoryBudget::Reservation* held : {&held_a, &held_b}) {
    auto work = budget.ReserveWork(/*bytes=*/40, In(std::chrono::seconds(1)));
    ASSERT_TRUE(work.ok()) << work.status();
    budget.Commit(*work, *held, /*held_bytes=*/40);  // the turn keeps what the step made
    EXPECT_EQ(work->bytes(), 0);
  }
  EXPECT_EQ(budget.used_bytes(), 80);
  // 80 held + 30 can never fit: refused at once, not at the deadline.
  const auto start = Clock::now();
  auto refused = budget.ReserveWork(/*bytes=*/30, In(std::chrono::seconds(10)));
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(1));
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(refused.status().message(), HasSubstr("following.max_turn_memory_mb"));
  // A call that ends gives its turn's memory back.
  held_a.Release();
  EXPECT_EQ(budget.used_bytes(), 40);
  EXPECT_TRUE(budget.ReserveWork(/*bytes=*/30, In(std::chrono::seconds(1))).ok());
  EXPECT_EQ(budget.used_bytes(), 40);  // the temporary above was released
}

TEST(TurnMemoryBudgetTest, WorkWaitsForOtherWorkThenGetsIt) {
  TurnMemoryBudget budget(/*limit_bytes=*/100);
  auto first = budget.ReserveWork(/*bytes=*/80, In(std::chrono::seconds(1)));
  ASSERT_TRUE(first.ok());
  std::atomic<bool> released{false};
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    released = true;
    first->Release();
  });
  auto second = budget.ReserveWork(/*bytes=*/50, In(std::chrono::seconds(10)));
  EXPECT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(released) << "got its work before the first one's was released";
  other.join();
  EXPECT_EQ(budget.used_bytes(), 50);
  EXPECT_EQ(budget.peak_bytes(), 80);
}

TEST(TurnMemoryBudgetTest, WaitingEndsAtTheDeadlineOrCancellation) {
  TurnMemoryBudget budget(/*limit_bytes=*/100);
  auto first = budget.ReserveWork(/*bytes=*/80, In(std::chrono::seconds(1)));
  ASSERT_TRUE(first.ok());
  auto late = budget.ReserveWork(/*bytes=*/50, In(std::chrono::milliseconds(150)));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(late.status().message(), HasSubstr("following.max_turn_memory_mb"));
  auto cancelled =
      budget.ReserveWork(/*bytes=*/50, In(std::chrono::seconds(10)), [] { return true; });
  EXPECT_EQ(cancelled.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(budget.used_bytes(), 80);
}

// Four "calls" of 50 frames each, each frame's work 30-60 of a 100 limit
// and each keeping 1 after it: all finish (work queues rather than fails)
// and the total, watched all along, never passes the limit.
TEST(TurnMemoryBudgetTest, ConcurrentCallsStayWithinTheLimit) {
  constexpr std::int64_t kLimit = 100;
  TurnMemoryBudget budget(kLimit);
  std::atomic<bool> done{false};
  std::atomic<std::int64_t> most{0};
  std::thread watcher([&] {
    while (!done) {
      const std::int64_t used = budget.used_bytes();
      std::int64_t seen = most;
      while (used > seen && !most.compare_exchange_weak(seen, used)) {
      }
    }
  });
  std::atomic<int> failures{0};
  std::vector<std::thread> calls;
  for (int c = 0; c < 4; ++c) {
    calls.emplace_back([&, c] {
      TurnMemoryBudget::Reservation held = budget.Hold();
      for (int frame = 0; frame < 50; ++frame) {
        auto work =
            budget.ReserveWork(30 + (c * 7 + frame * 13) % 31, In(std::chrono::seconds(30)));
        if (!work.ok()) {
          ++failures;
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        budget.Commit(*work, held, /*held_bytes=*/frame < 5 ? frame + 1 : 5);
      }
    });
  }
  for (std::thread& call : calls) call.join();
  done = true;
  watcher.join();
  EXPECT_EQ(failures, 0);
  EXPECT_LE(most, kLimit);
  EXPECT_LE(budget.peak_bytes(), kLimit);
  EXPECT_EQ(budget.used_bytes(), 0);
}

}  // namespace
}  // namespace pmf::following
