// A frame's depth from the bytes a robot sends: millimetres and metres, what
// counts as "no depth", and the errors that name the field.
#include "pmf/follow/frame_depth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace pmf::follow {
namespace {

using ::testing::HasSubstr;

template <class T>
std::span<const std::uint8_t> Bytes(const std::vector<T>& values) {
  return {reinterpret_cast<const std::uint8_t*>(values.data()), values.size() * sizeof(T)};
}

TEST(DepthFromMapTest, MillimetresBecomeMetres) {
  const std::vector<std::uint16_t> mm = {1000, 2500, 0, 65535, 1, 3800};
  const auto depth = DepthFromMap(Bytes(mm), 3, 2, DepthMapFormat::kUint16Millimetres,
                                  cv::Size(3, 2), core::ImageLimits{});
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_FLOAT_EQ(depth->at<float>(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(depth->at<float>(0, 1), 2.5f);
  EXPECT_FLOAT_EQ(depth->at<float>(0, 2), 0.0f);
  EXPECT_FLOAT_EQ(depth->at<float>(1, 2), 3.8f);
}

TEST(DepthFromMapTest, NonFiniteAndNegativeMetresMeanNoDepth) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> m = {1.5f, nan, inf, -2.0f};
  const auto depth = DepthFromMap(Bytes(m), 2, 2, DepthMapFormat::kFloat32Metres, cv::Size(2, 2),
                                  core::ImageLimits{});
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_FLOAT_EQ(depth->at<float>(0, 0), 1.5f);
  EXPECT_FLOAT_EQ(depth->at<float>(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(depth->at<float>(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(depth->at<float>(1, 1), 0.0f);
}

TEST(DepthFromMapTest, AMapOfAnotherSizeOrByteCountIsRefusedByName) {
  const std::vector<std::uint16_t> mm(6, 1000);
  const auto other_size = DepthFromMap(Bytes(mm), 3, 2, DepthMapFormat::kUint16Millimetres,
                                       cv::Size(2, 3), core::ImageLimits{});
  EXPECT_EQ(other_size.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(other_size.status().message(), HasSubstr("registered"));
  const auto short_data = DepthFromMap(Bytes(mm), 3, 2, DepthMapFormat::kFloat32Metres,
                                       cv::Size(3, 2), core::ImageLimits{});
  EXPECT_EQ(short_data.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(short_data.status().message(), HasSubstr("FLOAT32_M needs 24"));
}

TEST(DepthFromMapTest, MorePixelsThanTheLimitIsResourceExhausted) {
  const std::vector<std::uint16_t> mm(6, 1000);
  core::ImageLimits limits;
  limits.max_pixels = 5;
  const auto depth =
      DepthFromMap(Bytes(mm), 3, 2, DepthMapFormat::kUint16Millimetres, cv::Size(3, 2), limits);
  EXPECT_EQ(depth.status().code(), absl::StatusCode::kResourceExhausted);
}

TEST(StereoCameraTest, NeedsAPositiveFocalLengthAndBaselineAndAPrincipalPointInside) {
  const cv::Size size(640, 480);
  EXPECT_TRUE(StereoCamera({700, 0.12, 320, 240}, size).ok());
  EXPECT_THAT(StereoCamera({0, 0.12, 320, 240}, size).status().message(),
              HasSubstr("focal_length_px and baseline_m"));
  EXPECT_THAT(StereoCamera({700, -1, 320, 240}, size).status().message(),
              HasSubstr("focal_length_px and baseline_m"));
  EXPECT_THAT(StereoCamera({700, 0.12, 640, 240}, size).status().message(),
              HasSubstr("principal point"));
}

TEST(GuessCameraTest, SixtyDegreesAcrossAndCentred) {
  const CameraIntrinsics camera = GuessCamera(cv::Size(640, 480));
  EXPECT_NEAR(2.0 * std::atan(320.0 / camera.fx) * 180.0 / M_PI, 60.0, 1e-9);
  EXPECT_DOUBLE_EQ(camera.cx, 319.5);
  EXPECT_DOUBLE_EQ(camera.cy, 239.5);
}

TEST(DepthFromPairTest, APairOfTwoSizesIsRefused) {
  const cv::Mat left(48, 64, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat right(48, 32, CV_8UC3, cv::Scalar::all(0));
  const auto depth = DepthFromPair(left, right, GuessCamera(left.size()), 0.12, {});
  EXPECT_EQ(depth.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(depth.status().message(), HasSubstr("one size"));
}

}  // namespace
}  // namespace pmf::follow
