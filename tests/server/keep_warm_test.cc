// KeepWarm and Pipeline::WarmUp with the real pose model: a warm-up runs the
// whole frame path on a synthetic frame and resets the idle clock; an idle
// pipeline gets a warm-up per idle period, a busy one none, and 0 is off.
#include "server/keep_warm.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "pmf/pipeline/pipeline.h"

namespace pmf::server {
namespace {

using namespace std::chrono_literals;

std::unique_ptr<pipeline::Pipeline> RealPipeline() {
  auto pipeline = pipeline::Pipeline::Create(pipeline::PipelineConfig{});
  EXPECT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  return pipeline.ok() ? std::move(*pipeline) : nullptr;
}

TEST(PipelineWarmUpTest, RunsAFrameAndResetsTheIdleClock) {
  auto pipeline = RealPipeline();
  ASSERT_NE(pipeline, nullptr);
  std::this_thread::sleep_for(200ms);
  ASSERT_GE(pipeline->IdleFor(), 200ms);
  ASSERT_TRUE(pipeline->WarmUp().ok());
  EXPECT_LT(pipeline->IdleFor(), 150ms);
}

TEST(KeepWarmTest, AnIdlePipelineIsWarmedOncePerIdlePeriod) {
  auto pipeline = RealPipeline();
  ASSERT_NE(pipeline, nullptr);
  constexpr auto kPeriod = 300ms;
  const auto start = std::chrono::steady_clock::now();
  const KeepWarm keep_warm(pipeline.get(), kPeriod);
  // Counted against the idle periods that really passed, not against a
  // fixed wall time: on a loaded machine a warm-up (the whole frame path)
  // can take longer than a period, so fewer fit in any given time, but the
  // second must come while the pipeline is left alone.
  const auto deadline = start + 20s;
  while (keep_warm.warm_ups() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  const int warm_ups = keep_warm.warm_ups();
  const auto periods = (std::chrono::steady_clock::now() - start) / kPeriod;
  EXPECT_GE(warm_ups, 2) << "in " << periods << " idle periods";
  // Never more than one per period that passed (+1: the one in progress).
  EXPECT_LE(warm_ups, periods + 1);
  // The warm-ups reset the idle clock: the pipeline, made before `start`,
  // has been idle for less than the test has run.
  EXPECT_LT(pipeline->IdleFor(), std::chrono::steady_clock::now() - start);
}

TEST(KeepWarmTest, ABusyPipelineIsNotWarmed) {
  auto pipeline = RealPipeline();
  ASSERT_NE(pipeline, nullptr);
  const KeepWarm keep_warm(pipeline.get(), 1s);
  const cv::Mat frame(480, 640, CV_8UC3, cv::Scalar::all(90));
  const auto until = std::chrono::steady_clock::now() + 2500ms;
  while (std::chrono::steady_clock::now() < until) {
    ASSERT_TRUE(pipeline->Analyze(frame).ok());
    std::this_thread::sleep_for(100ms);  // a 10 Hz camera
  }
  EXPECT_EQ(keep_warm.warm_ups(), 0);
}

TEST(KeepWarmTest, ZeroIsOff) {
  auto pipeline = RealPipeline();
  ASSERT_NE(pipeline, nullptr);
  const KeepWarm keep_warm(pipeline.get(), 0ms);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(keep_warm.warm_ups(), 0);
  EXPECT_GE(pipeline->IdleFor(), 300ms);
}

}  // namespace
}  // namespace pmf::server
