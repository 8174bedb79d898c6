// The quality gate on hand-built observations: a tiny face and a blurred chip
// are rejected with a reason, a large sharp face passes.
#include "pmf/face/face_quality.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace pmf::face {
namespace {

// A chip with fine detail: a 3 px checkerboard, far sharper than any face chip.
cv::Mat SharpChip() {
  cv::Mat chip(kChipSize, kChipSize, CV_8UC3);
  for (int y = 0; y < chip.rows; ++y) {
    for (int x = 0; x < chip.cols; ++x) {
      const uchar v = ((x / 3 + y / 3) % 2) ? 220 : 30;
      chip.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
    }
  }
  return chip;
}

// Eye corners placed so the eye centres are `eye_distance` px apart.
FaceObservation Observation(float eye_distance, cv::Mat chip) {
  FaceObservation face;
  const float half = eye_distance / 2;
  face.landmarks = {cv::Point2f(100 + half + 5, 100), cv::Point2f(100 + half - 5, 100),
                    cv::Point2f(100 - half - 5, 100), cv::Point2f(100 - half + 5, 100),
                    cv::Point2f(100, 100 + half)};
  face.chip = std::move(chip);
  return face;
}

TEST(FaceQualityTest, DefaultsAreValid) { EXPECT_TRUE(QualityConfig{}.Validate().ok()); }

TEST(FaceQualityTest, EyeDistanceIsBetweenTheEyeCentres) {
  EXPECT_NEAR(EyeDistance(Observation(/*eye_distance=*/42, SharpChip())), 42.0f, 1e-4f);
}

TEST(FaceQualityTest, LargeSharpFacePasses) {
  const QualityConfig config;
  const Quality quality = AssessQuality(Observation(/*eye_distance=*/80, SharpChip()),
                                        /*detector_confidence=*/1.0f, config);
  EXPECT_TRUE(quality.usable) << quality.reason;
  EXPECT_TRUE(quality.reason.empty());
}

TEST(FaceQualityTest, TinyFaceIsRejected) {
  const QualityConfig config;
  const Quality quality = AssessQuality(Observation(/*eye_distance=*/4, SharpChip()), 1.0f, config);
  EXPECT_FALSE(quality.usable);
  EXPECT_NE(quality.reason.find("too small"), std::string::npos) << quality.reason;
}

TEST(FaceQualityTest, BlurredChipIsRejected) {
  cv::Mat blurred;
  cv::GaussianBlur(SharpChip(), blurred, cv::Size(), /*sigmaX=*/6.0);
  const QualityConfig config;
  const Quality quality = AssessQuality(Observation(80, blurred), 1.0f, config);
  EXPECT_FALSE(quality.usable);
  EXPECT_LT(quality.sharpness, config.min_sharpness);
  EXPECT_NE(quality.reason.find("blurred"), std::string::npos) << quality.reason;
}

TEST(FaceQualityTest, LowDetectorConfidenceIsRejectedWhenAsked) {
  QualityConfig config;
  config.min_detector_confidence = 0.5f;
  const Quality quality = AssessQuality(Observation(80, SharpChip()), 0.2f, config);
  EXPECT_FALSE(quality.usable);
  EXPECT_NE(quality.reason.find("confidence"), std::string::npos) << quality.reason;
}

TEST(FaceQualityTest, RejectsNegativeThresholds) {
  QualityConfig config;
  config.min_sharpness = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.min_face_px = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::face
