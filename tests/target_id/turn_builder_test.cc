// The incremental model builder (turn_builder.h) on the hand-made pattern
// turns: a turn fed frame by frame is AppearanceModel::Build's model; a long
// turn keeps a bounded number of regions, regularly spaced, and the model's
// picks stay regular; what it holds is features, far less than the frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/turn_builder.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

using synthetic::kPatternTurnFrames;
using synthetic::SmallConfig;

// [byte] of one decoded turn frame as the caller had it: BGR + float depth.
std::int64_t FrameBytes(const TurnFrame& frame) {
  return static_cast<std::int64_t>(frame.bgr.total() * frame.bgr.elemSize() +
                                   frame.depth_m.total() * frame.depth_m.elemSize());
}

void ExpectSameModel(const AppearanceModel& a, const AppearanceModel& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.turn_frames(), b.turn_frames());
  EXPECT_EQ(a.representatives(), b.representatives());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.image(i).turn_frame, b.image(i).turn_frame) << "model image " << i;
    EXPECT_EQ(a.image(i).size, b.image(i).size) << "model image " << i;
    ASSERT_EQ(a.image(i).features.size(), b.image(i).features.size()) << "model image " << i;
    EXPECT_EQ(
        cv::norm(a.image(i).features.descriptors, b.image(i).features.descriptors, cv::NORM_INF),
        0.0)
        << "model image " << i;
    for (double d : a.config().threshold_distances_m) {
      EXPECT_EQ(a.Threshold(i, d), b.Threshold(i, d)) << "model image " << i << " at " << d;
    }
  }
}

TEST(TurnBuilderTest, FrameByFrameIsBuildsModelAndPicksAreBuildsRegularOnes) {
  const std::vector<TurnFrame> turn = synthetic::PatternTurn(/*seed=*/1);
  auto built = AppearanceModel::Build(turn, SmallConfig());
  ASSERT_TRUE(built.ok()) << built.status();
  auto builder = TurnBuilder::Create(SmallConfig());
  ASSERT_TRUE(builder.ok()) << builder.status();
  for (const TurnFrame& frame : turn) ASSERT_TRUE(builder->Add(frame).ok());
  // 24 frames, 2 x 12 regions kept: every frame's, so the picks are exactly
  // every other frame (PickFrames(24, 12)).
  EXPECT_EQ(builder->kept_regions(), kPatternTurnFrames);
  EXPECT_EQ(builder->stride(), 1);
  auto streamed = std::move(*builder).Finish();
  ASSERT_TRUE(streamed.ok()) << streamed.status();
  ExpectSameModel(*built, *streamed);
  for (const ModelImage& image : streamed->images()) EXPECT_EQ(image.turn_frame % 2, 0);
}

TEST(TurnBuilderTest, LongTurnKeepsBoundedRegionsAndRegularPicks) {
  constexpr int kFrames = 200;  // one turn, 8 x SmallConfig's 24 kept regions
  const std::vector<TurnFrame> turn = synthetic::PatternTurn(/*seed=*/2, kFrames);
  const AppearanceModelConfig config = SmallConfig();
  auto builder = TurnBuilder::Create(config);
  ASSERT_TRUE(builder.ok()) << builder.status();
  std::int64_t most_bytes = 0;
  for (const TurnFrame& frame : turn) {
    ASSERT_TRUE(builder->Add(frame).ok());
    EXPECT_LE(builder->kept_regions(), 2 * config.model_images);
    most_bytes = std::max(most_bytes, builder->bytes());
  }
  // 200 frames: stride 16 keeps frames 0, 16, ..., 192 (13 regions).
  EXPECT_EQ(builder->stride(), 16);
  EXPECT_EQ(builder->kept_regions(), 13);
  // Features (<= 150 x 540 B a frame) and 24 PNG crops at most, against
  // 200 frames of 400x300 BGR + depth (168 MB).
  const std::int64_t frames_bytes = kFrames * FrameBytes(turn.front());
  std::printf("200-frame turn: builder held at most %.2f MB, the frames %.1f MB\n",
              most_bytes / 1048576.0, frames_bytes / 1048576.0);
  EXPECT_LT(most_bytes, frames_bytes / 10);
  EXPECT_LE(most_bytes, kFrames * 150 * 540 + 2 * config.model_images * 2 * 400 * 300);
  EXPECT_GT(builder->FinishWorkBytes(), 0);

  auto model = std::move(*builder).Finish();
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->turn_frames(), kFrames);
  ASSERT_GE(model->size(), 3);
  ASSERT_LE(model->size(), config.model_images);
  // Picks: 12 of the 13 kept regions (PickFrames(13, 12)), so every model
  // image is a kept frame, and neighbouring picks are one or two strides apart.
  std::set<int> frames;
  for (const ModelImage& image : model->images()) {
    EXPECT_EQ(image.turn_frame % 16, 0) << image.turn_frame;
    frames.insert(image.turn_frame);
  }
  EXPECT_EQ(frames.size(), static_cast<std::size_t>(model->size()));
  EXPECT_EQ(model->image(0).turn_frame, 0);
  EXPECT_FALSE(model->representatives().empty());
}

TEST(TurnBuilderTest, WorkEstimatesGrowWithTheFrame) {
  const AppearanceModelConfig config;
  const std::int64_t hd = TurnBuilder::AddWorkBytes({1920, 1080}, config);
  // OpenCV SIFT's scale space of a 1080p frame is ~490 MB (turn_builder.cc).
  EXPECT_GT(hd, 480LL << 20);
  EXPECT_LT(hd, 600LL << 20);
  EXPECT_LT(TurnBuilder::AddWorkBytes({640, 480}, config), hd / 6);
}

TEST(TurnBuilderTest, BadFrameIsNamedAndTheBuilderGoesOn) {
  std::vector<TurnFrame> turn = synthetic::PatternTurn(/*seed=*/1);
  auto builder = TurnBuilder::Create(SmallConfig());
  ASSERT_TRUE(builder.ok());
  ASSERT_TRUE(builder->Add(turn[0]).ok());
  TurnFrame bad = turn[1];
  bad.depth_m = cv::Mat(10, 10, CV_32F, cv::Scalar(1.0));
  const core::Status status = builder->Add(bad);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("turn frame 1"), std::string::npos) << status;
  EXPECT_EQ(builder->frames(), 1);
  EXPECT_EQ(TurnBuilder::Create(SmallConfig())->frames(), 0);
  auto empty = TurnBuilder::Create(SmallConfig());
  EXPECT_EQ(std::move(*empty).Finish().status().code(), absl::StatusCode::kInvalidArgument);
  AppearanceModelConfig none = SmallConfig();
  none.model_images = 0;
  EXPECT_EQ(TurnBuilder::Create(none).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::target_id
