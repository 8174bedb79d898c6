// The pool-or-caller choice fed with the times measured on this 2-core
// machine (pool_or_caller.h): idle, pool 11.5 ms and caller 13.6 ms; with a
// second server busy, pool ~150 ms and caller ~20 ms.
#include "pmf/nn/pool_or_caller.h"

#include <gtest/gtest.h>

#include <functional>

namespace pmf::nn {
namespace {

using Mode = PoolOrCaller::Mode;

// Runs n inferences whose times come from `ms`; returns how many ran on the pool.
int RunInferences(PoolOrCaller& choice, int n, const std::function<double(Mode)>& ms) {
  int on_pool = 0;
  for (int i = 0; i < n; ++i) {
    const Mode mode = choice.Next();
    on_pool += mode == Mode::kPool;
    choice.Record(mode, ms(mode));
  }
  return on_pool;
}

double Idle(Mode mode) { return mode == Mode::kPool ? 11.5 : 13.6; }
double Busy(Mode mode) { return mode == Mode::kPool ? 150.0 : 20.0; }

TEST(PoolOrCallerTest, MeasuresThePoolThenTheCallerAfterAWarmUpRunEach) {
  PoolOrCaller choice;
  EXPECT_EQ(choice.Next(), Mode::kPool);
  choice.Record(Mode::kPool, 90.0);  // first run: page faults, not counted
  EXPECT_EQ(choice.EstimateMs(Mode::kPool), 0.0);
  EXPECT_EQ(choice.Next(), Mode::kPool);
  choice.Record(Mode::kPool, 11.5);
  EXPECT_EQ(choice.Next(), Mode::kCaller);
  choice.Record(Mode::kCaller, 50.0);
  EXPECT_EQ(choice.Next(), Mode::kCaller);
  choice.Record(Mode::kCaller, 13.6);
  EXPECT_DOUBLE_EQ(choice.EstimateMs(Mode::kPool), 11.5);
  EXPECT_DOUBLE_EQ(choice.EstimateMs(Mode::kCaller), 13.6);
  EXPECT_EQ(choice.Next(), Mode::kPool);
}

TEST(PoolOrCallerTest, AnIdleMachineStaysOnThePoolAndProbesLessAndLess) {
  PoolOrCaller choice;
  const int on_pool = RunInferences(choice, 1000, Idle);
  // 4 measuring runs, then probes of 2 runs after 16, 32, 64, ... runs.
  EXPECT_GE(on_pool, 1000 - 2 - 6 * PoolOrCaller::kProbeRuns);
  EXPECT_LT(on_pool, 1000);
}

TEST(PoolOrCallerTest, ABusyMachineMovesToTheCallerAndProbesThePoolRarely) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  // Contention starts: the pool's average crosses 1.1 x 13.6 ms at once.
  const int on_pool = RunInferences(choice, 1000, Busy);
  EXPECT_LE(on_pool, 2 + 6 * PoolOrCaller::kProbeRuns)
      << "two slow runs of three to notice, then doubling probes";
}

TEST(PoolOrCallerTest, OneProbeBringsThePoolBackWhenContentionEnds) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  RunInferences(choice, 300, Busy);
  EXPECT_EQ(choice.Next(), Mode::kCaller);
  // The caller's own average falls back within a few runs; the next pool
  // probe (at most kMaxProbeInterval runs away) is taken as it is.
  RunInferences(choice, PoolOrCaller::kMaxProbeInterval + 10, Idle);
  EXPECT_EQ(RunInferences(choice, 20, Idle), 20);
}

TEST(PoolOrCallerTest, ANoisySlowPoolRunKeepsThePool) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  ASSERT_EQ(choice.Next(), Mode::kPool);
  choice.Record(Mode::kPool, 40.0);  // one pool run slowed by something else
  EXPECT_EQ(choice.Next(), Mode::kPool) << "one slow run is no contention";
  choice.Record(Mode::kPool, 11.5);
  EXPECT_GE(RunInferences(choice, 10, Idle), 10 - PoolOrCaller::kProbeRuns)
      << "the pool, but for a probe of the caller";
  EXPECT_EQ(choice.Next(), Mode::kPool);
}

TEST(PoolOrCallerTest, TwoSlowPoolRunsInARowMoveToTheCaller) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(choice.Next(), Mode::kPool);
    choice.Record(Mode::kPool, 40.0);
  }
  EXPECT_EQ(choice.Next(), Mode::kCaller);
}

TEST(PoolOrCallerTest, AProbeRunDisturbedOnceStillBringsThePoolBack) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  RunInferences(choice, 30, Busy);  // two slow runs, 16 on the caller, a lost probe, 10 more
  ASSERT_EQ(choice.Next(), Mode::kCaller);
  choice.Record(Mode::kCaller, 13.6);
  // Contention is over; the first run of the next pool probe still meets
  // another process's spinning threads, its second does not.
  int after_probe = -1;  // runs since the disturbed probe run
  for (int i = 0; i < PoolOrCaller::kMaxProbeInterval + 10 && after_probe < 1; ++i) {
    const Mode mode = choice.Next();
    double ms = Idle(mode);
    if (after_probe >= 0) {
      ++after_probe;
    } else if (mode == Mode::kPool) {
      ms = 40.0;
      after_probe = 0;
    }
    choice.Record(mode, ms);
  }
  ASSERT_EQ(after_probe, 1) << "no pool probe came";
  // A one-run probe would have lost to the caller's 13.6 ms and kept it.
  EXPECT_EQ(RunInferences(choice, 10, Idle), 10);
}

// XnnpackGraph skips a pool probe whose ping is not answered in time.
TEST(PoolOrCallerTest, ASkippedProbeStaysOnTheCallerAndWaitsTwiceAsLong) {
  PoolOrCaller choice;
  RunInferences(choice, 100, Idle);
  RunInferences(choice, 30, Busy);  // two slow runs, 16 on the caller, a lost probe, 10 more
  ASSERT_EQ(choice.Next(), Mode::kCaller);
  choice.Record(Mode::kCaller, 20.0);
  // Skips the next probe; the inferences up to and including it.
  auto runs_to_probe = [&] {
    for (int i = 1; i <= 2 * PoolOrCaller::kMaxProbeInterval; ++i) {
      const Mode mode = choice.Next();
      if (choice.IsProbe(mode)) {
        EXPECT_EQ(mode, Mode::kPool);
        choice.SkipProbe();
        choice.Record(Mode::kCaller, 20.0);
        return i;
      }
      choice.Record(mode, Busy(mode));
    }
    return -1;
  };
  ASSERT_GT(runs_to_probe(), 0) << "no probe came";
  // Runs on the caller between two skipped probes, then between the next two.
  const int wait = runs_to_probe() - 1;
  const int next_wait = runs_to_probe() - 1;
  ASSERT_GT(wait, 0);
  EXPECT_EQ(next_wait, 2 * wait) << "a skipped probe doubles the wait, as a lost one does";
  EXPECT_GT(choice.EstimateMs(Mode::kPool), choice.EstimateMs(Mode::kCaller));
  EXPECT_EQ(choice.Next(), Mode::kCaller) << "no second run of a skipped probe";
}

}  // namespace
}  // namespace pmf::nn
