// Stereo depth on real data: OpenCV's aloe pair against its ground-truth
// disparity, rigs StereoDepth refuses, and bad input. What the images show is
// in labels/stereo.txt; the chessboard calibration tests are in
// stereo_calibration_test.cc.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "pmf/follow/stereo_depth.h"
#include "stereo_labels.h"

namespace pmf::follow {
namespace {

using testing::Labels;
using testing::LabelsDir;
using testing::ReadData;

// --- Aloe: a rectified pair with ground truth --------------------------------

struct DisparityErrors {
  double valid_fraction = 0.0;       // of GT-known pixels, SGBM gave a disparity
  double valid_fraction_band = 0.0;  // the same, right of SGBM's blind left band
  double bad1 = 0.0, bad2 = 0.0;     // of pixels with both, |d - gt| > 1 px, > 2 px
};

DisparityErrors Compare(const cv::Mat& disparity, const cv::Mat& gt_px, int band) {
  int known = 0, known_band = 0, valid = 0, valid_band = 0, bad1 = 0, bad2 = 0;
  for (int y = 0; y < gt_px.rows; ++y) {
    for (int x = 0; x < gt_px.cols; ++x) {
      const float gt = gt_px.at<float>(y, x), d = disparity.at<float>(y, x);
      if (gt <= 0.0f) continue;
      ++known;
      known_band += x >= band;
      if (d <= 0.0f) continue;
      ++valid;
      valid_band += x >= band;
      bad1 += std::abs(d - gt) > 1.0f;
      bad2 += std::abs(d - gt) > 2.0f;
    }
  }
  return {static_cast<double>(valid) / known, static_cast<double>(valid_band) / known_band,
          static_cast<double>(bad1) / valid, static_cast<double>(bad2) / valid};
}

// OpenCV's aloeGT.png is the disparity in px at the images' full 1282x1110
// (scale 1; measured, see labels/stereo.txt). Half size (641x555) keeps the
// test fast: 80 ms of matching instead of 650 ms; the GT is halved with the
// images, in size and in value.
TEST(StereoDisparityTest, AloeMatchesGroundTruth) {
  const testing::StereoLabels& labels = Labels();
  const cv::Mat left_full = ReadData(labels.aloe_left, cv::IMREAD_COLOR);
  const cv::Mat right_full = ReadData(labels.aloe_right, cv::IMREAD_COLOR);
  const cv::Mat gt_full = ReadData(labels.aloe_gt, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left_full.empty() || right_full.empty() || gt_full.empty());
  ASSERT_EQ(gt_full.size(), left_full.size()) << "the GT is for the full-size images";

  constexpr double kScale = 0.5;
  cv::Mat left, right, gt_half, gt_px;
  cv::resize(left_full, left, {}, kScale, kScale, cv::INTER_AREA);
  cv::resize(right_full, right, {}, kScale, kScale, cv::INTER_AREA);
  cv::resize(gt_full, gt_half, left.size(), 0, 0, cv::INTER_NEAREST);  // keeps 0 = unknown
  gt_half.convertTo(gt_px, CV_32F, kScale / labels.aloe_gt_scale);

  // Half-size GT disparities run 20-106 px: search 0-111.
  StereoDepthConfig config;
  config.num_disparities = 112;
  const auto disparity = StereoDepth::ComputeDisparity(left, right, config);
  ASSERT_TRUE(disparity.ok()) << disparity.status();
  ASSERT_EQ(disparity->size(), left.size());
  ASSERT_EQ(disparity->type(), CV_32FC1);

  const DisparityErrors e = Compare(*disparity, gt_px, config.num_disparities);
  std::printf(
      "aloe 641x555: valid %.1f%% of GT pixels (%.1f%% right of the %d px band), "
      "bad > 1 px %.2f%%, bad > 2 px %.2f%%\n",
      100 * e.valid_fraction, 100 * e.valid_fraction_band, config.num_disparities, 100 * e.bad1,
      100 * e.bad2);
  // Measured: valid 72.6% (88.6% right of the band), bad > 1 px 4.76%,
  // bad > 2 px 3.42%. Bounds leave room for OpenCV builds, not for a broken
  // matcher (a wrong GT scale gives ~100% bad).
  EXPECT_GT(e.valid_fraction, 0.65);
  EXPECT_GT(e.valid_fraction_band, 0.80);
  EXPECT_LT(e.bad1, 0.07);
  EXPECT_LT(e.bad2, 0.05);
}

// --- Rigs StereoDepth refuses -------------------------------------------------

StereoCalibration SyntheticRig() {
  auto calibration = StereoCalibration::Load(LabelsDir() / "synthetic_rig.yaml");
  EXPECT_TRUE(calibration.ok()) << calibration.status();
  return calibration.ok() ? *calibration : StereoCalibration{};
}

TEST(StereoDepthTest, SwappedOrVerticalRigIsRejected) {
  StereoCalibration swapped = SyntheticRig();
  swapped.translation.at<double>(0) = 0.12;  // right camera to the left
  auto stereo = StereoDepth::Create(swapped, {});
  EXPECT_EQ(stereo.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(stereo.status().message().find("swapped"), std::string::npos) << stereo.status();

  StereoCalibration vertical = SyntheticRig();
  vertical.translation = (cv::Mat_<double>(3, 1) << 0.0, -0.12, 0.0);
  stereo = StereoDepth::Create(vertical, {});
  EXPECT_EQ(stereo.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(stereo.status().message().find("vertical"), std::string::npos) << stereo.status();
}

TEST(StereoDepthTest, IdealRigKeepsItsIntrinsics) {
  const auto stereo = StereoDepth::Create(SyntheticRig(), {});
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  const cv::Matx33d k = (*stereo)->rectified_camera_matrix();
  EXPECT_NEAR(k(0, 0), 400.0, 1e-6);  // [px]
  EXPECT_NEAR(k(0, 2), 256.0, 1e-6);
  EXPECT_NEAR(k(1, 2), 192.0, 1e-6);
  EXPECT_NEAR((*stereo)->baseline_m(), 0.12, 1e-12);
}

// --- Bad input ----------------------------------------------------------------

TEST(StereoDepthInputTest, BadImagesAreInvalidArgument) {
  const StereoDepthConfig config;
  const cv::Mat gray(384, 512, CV_8UC1, cv::Scalar(100));
  const cv::Mat bgr(384, 512, CV_8UC3, cv::Scalar(100, 100, 100));
  const cv::Mat cases[][2] = {
      {cv::Mat(), gray},                                           // empty
      {gray, cv::Mat(300, 512, CV_8UC1)},                          // sizes differ
      {cv::Mat(384, 512, CV_32FC1), gray},                         // float
      {cv::Mat(384, 512, CV_16UC1), cv::Mat(384, 512, CV_16UC1)},  // 16-bit
      {cv::Mat(384, 512, CV_8UC4), cv::Mat(384, 512, CV_8UC4)},    // BGRA
      {gray, bgr},                                                 // types differ
      {cv::Mat(384, 60, CV_8UC1), cv::Mat(384, 60, CV_8UC1)},      // narrower than the range
  };
  for (const auto& pair : cases) {
    const auto disparity = StereoDepth::ComputeDisparity(pair[0], pair[1], config);
    EXPECT_EQ(disparity.status().code(), absl::StatusCode::kInvalidArgument)
        << cv::typeToString(pair[0].type()) << " " << pair[0].size() << " / "
        << cv::typeToString(pair[1].type()) << " " << pair[1].size();
  }

  const auto stereo = StereoDepth::Create(SyntheticRig(), config);
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(100));
  auto depth = (*stereo)->Depth(small, small);
  EXPECT_EQ(depth.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(depth.status().message().find("512x384"), std::string::npos) << depth.status();
  EXPECT_EQ((*stereo)->Depth(cv::Mat(), gray).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*stereo)->Disparity(small, small).status().code(), absl::StatusCode::kInvalidArgument);
  // A flat grey pair is valid input: no texture, so no depth anywhere.
  depth = (*stereo)->Depth(bgr, gray);
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_EQ(cv::countNonZero(*depth), 0);
}

TEST(StereoDepthConfigTest, BadParametersAreInvalidArgument) {
  EXPECT_TRUE(StereoDepthConfig{}.Validate().ok());
  auto with = [](auto change) {
    StereoDepthConfig config;
    change(config);
    return config.Validate().code();
  };
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  EXPECT_EQ(with([](auto& c) { c.num_disparities = 50; }), kInvalid);  // not a multiple of 16
  EXPECT_EQ(with([](auto& c) { c.num_disparities = 0; }), kInvalid);
  EXPECT_EQ(with([](auto& c) { c.block_size = 4; }), kInvalid);  // even
  EXPECT_EQ(with([](auto& c) { c.p2_per_block_pixel = c.p1_per_block_pixel; }), kInvalid);
  EXPECT_EQ(with([](auto& c) { c.min_disparity = -1; }), kInvalid);
  EXPECT_EQ(with([](auto& c) { c.max_depth_m = c.min_depth_m; }), kInvalid);
  EXPECT_EQ(with([](auto& c) { c.rectify_alpha = 2.0; }), kInvalid);
  const cv::Mat gray(384, 512, CV_8UC1);
  StereoDepthConfig bad;
  bad.block_size = 4;
  EXPECT_EQ(StereoDepth::ComputeDisparity(gray, gray, bad).status().code(), kInvalid);
  EXPECT_EQ(StereoDepth::Create(SyntheticRig(), bad).status().code(), kInvalid);
}

TEST(DisparityToDepthTest, FocalTimesBaselineOverDisparity) {
  const cv::Mat disparity = (cv::Mat_<float>(1, 5) << 32.0f, 16.0f, 0.0f, -3.0f, NAN);
  const auto depth = DisparityToDepth(disparity, /*focal_px=*/400.0, /*baseline_m=*/0.12);
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_FLOAT_EQ(depth->at<float>(0), 1.5f);  // 400 * 0.12 / 32 [m]
  EXPECT_FLOAT_EQ(depth->at<float>(1), 3.0f);
  EXPECT_EQ(depth->at<float>(2), 0.0f);  // unknown
  EXPECT_EQ(depth->at<float>(3), 0.0f);
  EXPECT_EQ(depth->at<float>(4), 0.0f);
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  EXPECT_EQ(DisparityToDepth(cv::Mat(), 400.0, 0.12).status().code(), kInvalid);
  EXPECT_EQ(DisparityToDepth(cv::Mat(2, 2, CV_16SC1), 400.0, 0.12).status().code(), kInvalid);
  EXPECT_EQ(DisparityToDepth(disparity, 0.0, 0.12).status().code(), kInvalid);
  EXPECT_EQ(DisparityToDepth(disparity, 400.0, -0.12).status().code(), kInvalid);
}

}  // namespace
}  // namespace pmf::follow