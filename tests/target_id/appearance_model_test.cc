// Building the appearance model (paper 000 sections 3.2-3.4.1) from
// synthetic turns of hand-made patterns: which frames become model images,
// the threshold curves, the representatives, and what bad input gets.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pmf/target_id/appearance_model.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

using synthetic::kPatternTurnFrames;
using synthetic::SmallConfig;

std::vector<TurnFrame> Turn(int frames = kPatternTurnFrames) {
  return synthetic::PatternTurn(/*seed=*/1, frames);
}

// Angle [deg] of a turn frame of a `frames`-frame turn.
double AngleOf(int turn_frame, int frames) { return 360.0 * turn_frame / frames; }

TEST(AppearanceModelTest, ModelImagesAreTheTexturedPickedFrames) {
  auto model = AppearanceModel::Build(Turn(), SmallConfig());
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->turn_frames(), kPatternTurnFrames);
  // 12 of 24 picked, every other frame (30 degrees); the blurred back has
  // too few features, the front and the oblique views stay.
  ASSERT_GE(model->size(), 5);
  ASSERT_LE(model->size(), 12);
  int previous = -1;
  for (const ModelImage& image : model->images()) {
    EXPECT_EQ(image.turn_frame % 2, 0);
    EXPECT_GT(image.turn_frame, previous);  // turn order
    previous = image.turn_frame;
    EXPECT_GE(image.features.size(), SmallConfig().min_features);
    EXPECT_LE(image.features.size(), SmallConfig().match.max_features);
    const double angle = AngleOf(image.turn_frame, kPatternTurnFrames);
    EXPECT_TRUE(std::cos(angle * std::numbers::pi / 180.0) > 0.0)
        << "a back view at " << angle << " deg";
  }
  EXPECT_EQ(model->image(0).turn_frame, 0);  // the front is a model image
}

TEST(AppearanceModelTest, ThresholdFallsWithDistanceAndKeepsTheFloor) {
  auto model = AppearanceModel::Build(Turn(), SmallConfig());
  ASSERT_TRUE(model.ok()) << model.status();
  const ModelImage& front = model->image(0);
  // At the model distance the shrunk image is the image: every feature matches.
  EXPECT_NEAR(front.threshold.Predicted(1.0), front.features.size(), 2.0);
  EXPECT_NEAR(model->Threshold(0, 1.0),
              std::max(SmallConfig().min_threshold,
                       SmallConfig().threshold_fraction * front.threshold.Predicted(1.0)),
              1e-9);
  EXPECT_LT(front.threshold.Predicted(2.5), 0.7 * front.threshold.Predicted(1.0));
  for (int i = 0; i < model->size(); ++i) {
    for (double d = 0.5; d <= 6.0; d += 0.25) {
      EXPECT_GE(model->Threshold(i, d), SmallConfig().min_threshold);
    }
  }
  EXPECT_EQ(model->Threshold(-1, 1.0), 0.0);
  EXPECT_EQ(model->Threshold(model->size(), 1.0), 0.0);
}

// The model keeps the keypoints that are still found at a distance, not the
// strongest at 1 m: the front's kept features match the front shrunk to the
// farthest threshold distance better than its strongest keypoints do.
TEST(AppearanceModelTest, KeepsTheFeaturesThatSurviveTheDistance) {
  AppearanceModelConfig config = SmallConfig();
  config.match.max_features = 40;
  const std::vector<TurnFrame> turn = Turn();
  auto model = AppearanceModel::Build(turn, config);
  ASSERT_TRUE(model.ok()) << model.status();
  const ModelImage& front = model->image(0);
  ASSERT_EQ(front.features.size(), 40);

  cv::Mat gray;
  cv::cvtColor(turn[0].bgr, gray, cv::COLOR_BGR2GRAY);
  const cv::Rect box(static_cast<int>(turn[0].box.x), static_cast<int>(turn[0].box.y),
                     static_cast<int>(turn[0].box.width), static_cast<int>(turn[0].box.height));
  const cv::Mat crop = box.area() > 0 ? gray(box) : gray;
  auto strongest = ExtractFeatures(crop, cv::Mat(), /*keep=*/40);
  ASSERT_TRUE(strongest.ok());
  const double far_m = config.threshold_distances_m.back();
  cv::Mat far;
  cv::resize(crop, far, {}, config.model_distance_m / far_m, config.model_distance_m / far_m,
             cv::INTER_AREA);
  auto seen = ExtractFeatures(far, cv::Mat(), config.match);
  ASSERT_TRUE(seen.ok());
  auto kept_count = CountMatches(front.features, *seen, config.match);
  auto strongest_count = CountMatches(*strongest, *seen, config.match);
  ASSERT_TRUE(kept_count.ok() && strongest_count.ok());
  EXPECT_GT(kept_count->inliers, strongest_count->inliers)
      << "kept " << kept_count->inliers << " vs strongest " << strongest_count->inliers
      << " inliers at " << far_m << " m";
}

TEST(AppearanceModelTest, RepresentativesAreDistinctModelImages) {
  auto model = AppearanceModel::Build(Turn(), SmallConfig());
  ASSERT_TRUE(model.ok()) << model.status();
  const std::vector<int>& reps = model->representatives();
  EXPECT_EQ(static_cast<int>(reps.size()), std::min(SmallConfig().representatives, model->size()));
  EXPECT_EQ(std::set<int>(reps.begin(), reps.end()).size(), reps.size());
  for (int r : reps) {
    EXPECT_GE(r, 0);
    EXPECT_LT(r, model->size());
  }
}

TEST(AppearanceModelTest, NeighboursAreCircular) {
  auto model = AppearanceModel::Build(Turn(), SmallConfig());
  ASSERT_TRUE(model.ok()) << model.status();
  const int n = model->size();
  EXPECT_EQ(model->Neighbour(0, -1), n - 1);
  EXPECT_EQ(model->Neighbour(n - 1, 1), 0);
  EXPECT_EQ(model->Neighbour(1, 1), 2 % n);
  EXPECT_EQ(model->Neighbour(0, -2 * n - 1), n - 1);
}

TEST(AppearanceModelTest, ShortTurnMakesEveryFrameAModelImage) {
  // 8 frames, 12 wanted: all are picked; the representatives then come from
  // the model images matched against each other.
  auto model = AppearanceModel::Build(Turn(/*frames=*/8), SmallConfig());
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->turn_frames(), 8);
  EXPECT_GE(model->size(), 3);  // front, and the two 45-degree views
  EXPECT_FALSE(model->representatives().empty());
}

TEST(AppearanceModelTest, WithoutDepthTheWholeBoxIsForeground) {
  std::vector<TurnFrame> turn = Turn();
  for (TurnFrame& frame : turn) frame.depth_m.release();
  auto with_background = AppearanceModel::Build(turn, SmallConfig());
  ASSERT_TRUE(with_background.ok()) << with_background.status();
  // The textured wall inside the box gives the back views features too.
  auto with_depth = AppearanceModel::Build(Turn(), SmallConfig());
  ASSERT_TRUE(with_depth.ok());
  EXPECT_GT(with_background->size(), with_depth->size());
}

TEST(AppearanceModelTest, UntexturedTurnIsRejected) {
  std::vector<TurnFrame> turn = Turn();
  for (TurnFrame& frame : turn) frame.bgr.setTo(cv::Scalar(90, 90, 90));
  auto model = AppearanceModel::Build(turn, SmallConfig());
  EXPECT_EQ(model.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(model.status().message().find("no usable model image"), std::string::npos)
      << model.status();
}

TEST(AppearanceModelTest, BadFramesAreRejectedByIndex) {
  EXPECT_EQ(AppearanceModel::Build({}, SmallConfig()).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::vector<TurnFrame> turn = Turn();
  turn[3].depth_m = cv::Mat(10, 10, CV_32F, cv::Scalar(1.0));  // wrong size
  auto model = AppearanceModel::Build(turn, SmallConfig());
  EXPECT_EQ(model.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(model.status().message().find("turn frame 3"), std::string::npos) << model.status();
  // Frame 3 is no model image (12 of 24: the even ones) but the second
  // sequence is checked as strictly.

  turn = Turn();
  turn[0].box = {/*x=*/900, /*y=*/900, /*width=*/50, /*height=*/50};  // outside 400x300
  EXPECT_EQ(AppearanceModel::Build(turn, SmallConfig()).status().code(),
            absl::StatusCode::kInvalidArgument);
  turn = Turn();
  turn[0].box.width = std::nanf("");
  EXPECT_EQ(AppearanceModel::Build(turn, SmallConfig()).status().code(),
            absl::StatusCode::kInvalidArgument);
  turn = Turn();
  turn[6].bgr = cv::Mat();
  EXPECT_EQ(AppearanceModel::Build(turn, SmallConfig()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(AppearanceModelConfigTest, DefaultsAreThePapers) {
  const AppearanceModelConfig c;
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.model_images, 30);
  EXPECT_EQ(c.foreground_depth_m, 1.0);
  EXPECT_EQ(c.foreground_tolerance_m, 0.5);
  EXPECT_EQ(c.min_features, 20);
  EXPECT_EQ(c.threshold_fraction, 0.1);  // not the paper's 0.3: see appearance_model.h
  EXPECT_EQ(c.representatives, 6);
  EXPECT_EQ(c.model_distance_m, 1.0);
  ASSERT_EQ(c.threshold_distances_m.size(), 13u);
  EXPECT_EQ(c.threshold_distances_m.front(), 1.0);
  EXPECT_EQ(c.threshold_distances_m.back(), 4.0);
}

TEST(AppearanceModelConfigTest, RejectsBadValues) {
  const auto rejected = [](auto change) {
    AppearanceModelConfig c;
    change(c);
    return c.Validate().code() == absl::StatusCode::kInvalidArgument;
  };
  EXPECT_TRUE(rejected([](auto& c) { c.model_images = 0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.foreground_depth_m = 0.0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.foreground_tolerance_m = std::nan(""); }));
  EXPECT_TRUE(rejected([](auto& c) { c.min_features = -1; }));
  EXPECT_TRUE(rejected([](auto& c) { c.threshold_fraction = 0.0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.min_threshold = -1.0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.representatives = 0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.threshold_distances_m = {}; }));
  EXPECT_TRUE(rejected([](auto& c) { c.threshold_distances_m = {2.0, 1.0}; }));
  EXPECT_TRUE(rejected([](auto& c) { c.model_distance_m = -1.0; }));
  EXPECT_TRUE(rejected([](auto& c) { c.match.ratio = 2.0; }));
  AppearanceModelConfig none;
  none.model_images = 0;
  EXPECT_EQ(AppearanceModel::Build(Turn(), none).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::target_id
