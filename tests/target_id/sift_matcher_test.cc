// SIFT + ratio test + RANSAC homography inliers (paper 000 section 3.1) on
// hand-made patterns: the same pattern moved, scaled or squeezed matches,
// another pattern or a mirror image does not.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/sift_matcher.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

using synthetic::TexturedPatch;

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

Features Extract(const cv::Mat& gray, const cv::Mat& mask = {}, const MatchConfig& config = {}) {
  auto features = ExtractFeatures(gray, mask, config);
  EXPECT_TRUE(features.ok()) << features.status();
  return features.ok() ? *features : Features{};
}

MatchCount Count(const Features& model, const Features& input) {
  auto count = CountMatches(model, input, MatchConfig{});
  EXPECT_TRUE(count.ok()) << count.status();
  return count.ok() ? *count : MatchCount{};
}

// `image` resampled by `sx`, `sy` and placed at (dx, dy) in a grey canvas.
cv::Mat Warped(const cv::Mat& image, double sx, double sy, double dx, double dy) {
  const cv::Matx23d affine(sx, 0, dx, 0, sy, dy);
  cv::Mat out;
  cv::warpAffine(image, out, affine, {image.cols + 80, image.rows + 80}, cv::INTER_AREA,
                 cv::BORDER_CONSTANT, cv::Scalar(128));
  return out;
}

TEST(SiftMatcherTest, KeepsTheStrongestFeatures) {
  // The pattern has ~350 keypoints.
  auto strongest = ExtractFeatures(Gray(TexturedPatch({200, 240}, /*seed=*/1)), {}, /*keep=*/150);
  ASSERT_TRUE(strongest.ok());
  const Features& features = *strongest;
  EXPECT_EQ(features.size(), 150);
  for (int i = 1; i < features.size(); ++i) {
    EXPECT_GE(features.keypoints[i - 1].response, features.keypoints[i].response);
  }
  EXPECT_EQ(features.descriptors.rows, features.size());
  EXPECT_EQ(features.descriptors.cols, kSiftDescriptorSize);
  EXPECT_EQ(features.descriptors.type(), CV_32F);
}

TEST(SiftMatcherTest, MaskKeepsKeypointsOnTheForeground) {
  const cv::Mat gray = Gray(TexturedPatch({200, 240}, /*seed=*/1));
  cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 100, 240)).setTo(255);  // left half
  const Features features = Extract(gray, mask);
  ASSERT_GT(features.size(), 20);
  for (const cv::KeyPoint& k : features.keypoints) EXPECT_LT(k.pt.x, 100.5f);
}

TEST(SiftMatcherTest, SelfMatchIsAllInliers) {
  const Features features = Extract(Gray(TexturedPatch({200, 240}, /*seed=*/1)));
  const MatchCount count = Count(features, features);
  EXPECT_GE(count.inliers, features.size() - 2);
}

TEST(SiftMatcherTest, MovedScaledAndSqueezedPatternMatches) {
  const cv::Mat gray = Gray(TexturedPatch({200, 240}, /*seed=*/1));
  const Features model = Extract(gray);
  // Moved, half the size (2 m), squeezed to 60 % (turned 53 degrees).
  EXPECT_GE(Count(model, Extract(Warped(gray, 1.0, 1.0, 30, 20))).inliers, 100);
  EXPECT_GE(Count(model, Extract(Warped(gray, 0.5, 0.5, 10, 10))).inliers, 20);
  EXPECT_GE(Count(model, Extract(Warped(gray, 0.6, 1.0, 10, 10))).inliers, 30);
}

TEST(SiftMatcherTest, OtherPatternsAndMirrorsGiveNoEvidence) {
  const cv::Mat gray = Gray(TexturedPatch({200, 240}, /*seed=*/1));
  const Features model = Extract(gray);
  for (std::uint64_t seed = 2; seed < 8; ++seed) {
    const MatchCount other = Count(model, Extract(Gray(TexturedPatch({200, 240}, seed))));
    EXPECT_LT(other.inliers, AppearanceModelConfig{}.min_threshold) << "seed " << seed;
  }
  cv::Mat mirrored;
  cv::flip(gray, mirrored, /*flipCode=*/1);
  EXPECT_LT(Count(model, Extract(mirrored)).inliers, AppearanceModelConfig{}.min_threshold);
}

TEST(SiftMatcherTest, EmptyFeaturesMatchNothing) {
  const Features model = Extract(Gray(TexturedPatch({200, 240}, /*seed=*/1)));
  const Features none = Extract(cv::Mat(240, 200, CV_8UC1, cv::Scalar(90)));
  EXPECT_EQ(none.size(), 0);
  EXPECT_EQ(Count(model, none).inliers, 0);
  EXPECT_EQ(Count(none, model).tentative, 0);
}

TEST(SiftMatcherTest, RejectsBadImages) {
  const MatchConfig config;
  EXPECT_EQ(ExtractFeatures(cv::Mat(), {}, config).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ExtractFeatures(cv::Mat(10, 10, CV_32F), {}, config).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ExtractFeatures(cv::Mat(10, 10, CV_8UC3), {}, config).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      ExtractFeatures(cv::Mat(10, 10, CV_8UC1), cv::Mat(5, 5, CV_8UC1), config).status().code(),
      absl::StatusCode::kInvalidArgument);
  Features wrong;
  wrong.keypoints.resize(4);
  wrong.descriptors = cv::Mat(4, 64, CV_32F, cv::Scalar(0));
  const Features model = Extract(Gray(TexturedPatch({200, 240}, /*seed=*/1)));
  EXPECT_EQ(CountMatches(model, wrong, config).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MatchConfigTest, Validate) {
  EXPECT_TRUE(MatchConfig{}.Validate().ok());
  MatchConfig c;
  c.max_features = 3;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.max_input_features = 3;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.ratio = 0.0;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.ratio = 1.2;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.ransac_reprojection_px = -1.0;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.ransac_iterations = 0;
  EXPECT_FALSE(c.Validate().ok());
  c = {};
  c.ransac_confidence = 1.0;
  EXPECT_FALSE(c.Validate().ok());
}

}  // namespace
}  // namespace pmf::target_id
