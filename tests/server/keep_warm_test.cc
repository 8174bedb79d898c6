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
  const KeepWarm keep_warm(pipeline.get(), 300ms);
  std::this_thread::sleep_for(1700ms);
  // About 5 (one per 300 ms plus a warm-up's own time); a loaded machine
  // may fit fewer, never more than the periods that passed.
  EXPECT_GE(keep_warm.warm_ups(), 2);
  EXPECT_LE(keep_warm.warm_ups(), 6);
  EXPECT_LT(pipeline->IdleFor(), 1s);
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
