// A person's distance and position from depth: hand-built depth maps for the
// cluster logic, then a rendered stereo pair of a textured person in front of
// a textured wall through the whole chain (rectify, SGBM, depth, locate).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pmf/follow/person_depth.h"
#include "pmf/follow/stereo_depth.h"

namespace pmf::follow {
namespace {

// The synthetic camera of labels/synthetic_rig.yaml: 512x384, f = 400 px,
// principal point at the centre, baseline 0.12 m.
constexpr int kWidth = 512, kHeight = 384;
constexpr double kFocalPx = 400.0, kBaselineM = 0.12;
const CameraIntrinsics kIntrinsics{kFocalPx, kFocalPx, kWidth / 2.0, kHeight / 2.0};

// --- Hand-built depth maps ---------------------------------------------------

cv::Mat Depth(float value) { return cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(value)); }

const core::Box kBox{/*x=*/206, /*y=*/92, /*width=*/100, /*height=*/200};  // centred on cx

// Fills `fraction` of the box's central part (the default 0.5 x 0.6) with
// `value`, left columns first.
void FillCentre(cv::Mat* depth, double fraction, float value) {
  const cv::Rect centre(231, 132, 50, 120);
  const int columns = static_cast<int>(std::round(fraction * centre.width));
  (*depth)(cv::Rect(centre.x, centre.y, columns, centre.height)).setTo(value);
}

TEST(LocatePersonTest, NearestClusterIgnoresBackgroundAndHoles) {
  // Of the central part's 50 columns: 10 hole, 20 person at 2 m, 20 wall at
  // 4 m. The median of the known depths would be 3 m.
  cv::Mat depth = Depth(4.0f);
  FillCentre(&depth, 0.6, 2.0f);
  FillCentre(&depth, 0.2, 0.0f);
  const auto location = LocatePerson(depth, kBox, kIntrinsics, {});
  ASSERT_TRUE(location.ok()) << location.status();
  EXPECT_FLOAT_EQ(location->x_m, 2.0);
  EXPECT_NEAR(location->y_m, 0.0, 1e-9);        // the box is centred on the optical axis
  EXPECT_EQ(location->depth_pixels, 20 * 120);  // the person's pixels only
}

TEST(LocatePersonTest, PersonBehindMostlyBackgroundStillWins) {
  cv::Mat depth = Depth(4.0f);
  FillCentre(&depth, 0.3, 2.0f);  // 30% person, 70% wall: the median would say 4 m
  const auto location = LocatePerson(depth, kBox, kIntrinsics, {});
  ASSERT_TRUE(location.ok()) << location.status();
  EXPECT_FLOAT_EQ(location->distance_m, 2.0);
}

TEST(LocatePersonTest, SparseNearMismatchesAreIgnored) {
  cv::Mat depth = Depth(3.0f);
  cv::RNG rng(7);
  for (int i = 0; i < 100; ++i) {  // 100 of 6000 central pixels at 0.6 m
    // Column first, then row: gcc's order of the former one-expression draw
    // (unspecified, so spelled out; clang drew the other way).
    const int col = rng.uniform(231, 281);
    const int row = rng.uniform(132, 252);
    depth.at<float>(row, col) = 0.6f;
  }
  const auto location = LocatePerson(depth, kBox, kIntrinsics, {});
  ASSERT_TRUE(location.ok()) << location.status();
  EXPECT_FLOAT_EQ(location->x_m, 3.0);
}

TEST(LocatePersonTest, SpreadDepthGivesTheClusterMedian) {
  // A person leaning: depth rising linearly 1.9-2.1 m down the box.
  cv::Mat depth = Depth(5.0f);
  for (int y = 0; y < kHeight; ++y) depth.row(y).setTo(1.9f + 0.2f * y / (kHeight - 1));
  const auto location = LocatePerson(depth, kBox, kIntrinsics, {});
  ASSERT_TRUE(location.ok()) << location.status();
  EXPECT_NEAR(location->x_m, 2.0, 0.01);  // [m] the centre row's depth
}

TEST(LocatePersonTest, RightOfCentreIsNegativeY) {
  // Box centre 100 px right of cx at 2 m: y = -100 / 400 * 2 = -0.5 m.
  const core::Box right{kBox.x + 100, kBox.y, kBox.width, kBox.height};
  const auto location = LocatePerson(Depth(2.0f), right, kIntrinsics, {});
  ASSERT_TRUE(location.ok()) << location.status();
  EXPECT_NEAR(location->y_m, -0.5, 1e-6);
  EXPECT_NEAR(location->x_m, 2.0, 1e-6);
  EXPECT_NEAR(location->distance_m, std::hypot(2.0, 0.5), 1e-6);
  EXPECT_NEAR(location->bearing_rad, std::atan2(-0.5, 2.0), 1e-9);  // clockwise: negative
  const core::Box left{kBox.x - 100, kBox.y, kBox.width, kBox.height};
  EXPECT_GT(LocatePerson(Depth(2.0f), left, kIntrinsics, {})->bearing_rad, 0.0);
}

TEST(LocatePersonTest, TooLittleDepthIsFailedPrecondition) {
  cv::Mat depth = Depth(0.0f);
  FillCentre(&depth, 0.05, 2.0f);  // 3 of 50 columns: 6% of the central part, need 10%
  const auto location = LocatePerson(depth, kBox, kIntrinsics, {});
  EXPECT_EQ(location.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(location.status().message().find("depth"), std::string::npos) << location.status();
  EXPECT_EQ(LocatePerson(Depth(NAN), kBox, kIntrinsics, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(LocatePersonTest, BadInputIsInvalidArgument) {
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  const cv::Mat depth = Depth(2.0f);
  EXPECT_EQ(LocatePerson(cv::Mat(), kBox, kIntrinsics, {}).status().code(), kInvalid);
  EXPECT_EQ(LocatePerson(cv::Mat(kHeight, kWidth, CV_16UC1), kBox, kIntrinsics, {}).status().code(),
            kInvalid);  // millimetres are not metres
  EXPECT_EQ(LocatePerson(depth, {600, 0, 50, 50}, kIntrinsics, {}).status().code(), kInvalid);
  EXPECT_EQ(LocatePerson(depth, {10, 10, 0, 50}, kIntrinsics, {}).status().code(), kInvalid);
  EXPECT_EQ(LocatePerson(depth, {NAN, 10, 50, 50}, kIntrinsics, {}).status().code(), kInvalid);
  EXPECT_EQ(LocatePerson(depth, kBox, {0.0, 400.0, 256.0, 192.0}, {}).status().code(), kInvalid);
  PersonDepthConfig config;
  config.central_width_fraction = 0.0;
  EXPECT_EQ(LocatePerson(depth, kBox, kIntrinsics, config).status().code(), kInvalid);
  // A box partly outside the image is clipped, not refused.
  EXPECT_TRUE(LocatePerson(depth, {-40, -40, 100, 200}, kIntrinsics, {}).ok());
}

TEST(ForegroundMaskTest, PaperBandOneMetrePlusMinusHalf) {
  const cv::Mat depth = (cv::Mat_<float>(1, 7) << 0.0f, 0.4f, 0.5f, 1.0f, 1.5f, 1.6f, NAN);
  const cv::Mat mask = ForegroundMask(depth, /*centre_m=*/1.0, /*tolerance_m=*/0.5);
  ASSERT_EQ(mask.type(), CV_8UC1);
  const std::vector<int> expected = {0, 0, 255, 255, 255, 0, 0};
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(mask.at<uchar>(i), expected[i]) << "depth " << depth.at<float>(i);
  // Unknown depth (0) stays background even when the band reaches 0.
  EXPECT_EQ(ForegroundMask(depth, 0.3, 0.5).at<uchar>(0), 0);
  EXPECT_TRUE(ForegroundMask(cv::Mat(), 1.0, 0.5).empty());
  EXPECT_TRUE(ForegroundMask(cv::Mat(2, 2, CV_8UC1), 1.0, 0.5).empty());
  EXPECT_TRUE(ForegroundMask(depth, 1.0, -0.1).empty());
}

// --- A rendered person in front of a wall, through the whole chain -----------

// Band-limited random texture (noise blurred at sigma 1.2 px, std ~40 grey
// levels) that SGBM can match and cubic interpolation can shift by sub-pixel
// amounts faithfully.
cv::Mat Texture(cv::Size size, cv::RNG& rng) {
  cv::Mat noise(size, CV_32FC1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, {0, 0}, 1.2);
  cv::Mat texture;
  noise.convertTo(texture, CV_32F, 40.0 / 0.23, 128.0);  // blurred std is ~0.23
  return texture;
}

// The person's silhouette on the left image, 1 inside: a metric body
// (torso, head, arms with a gap, legs with a gap) seen by a camera 1.2 m
// above the floor looking level. `lateral_m` > 0 is to the camera's right.
cv::Mat Silhouette(double distance_m, double lateral_m) {
  cv::Mat mask(kHeight, kWidth, CV_32FC1, cv::Scalar(0));
  auto u = [&](double x_m) { return kWidth / 2.0 + kFocalPx * (lateral_m + x_m) / distance_m; };
  auto v = [&](double h_m) { return kHeight / 2.0 - kFocalPx * (h_m - 1.2) / distance_m; };
  auto part = [&](double x0_m, double x1_m, double h0_m, double h1_m) {
    cv::rectangle(mask, cv::Point2d(u(x0_m), v(h1_m)), cv::Point2d(u(x1_m), v(h0_m)), 1.0,
                  cv::FILLED);
  };
  part(-0.22, 0.22, 0.85, 1.45);   // torso
  part(-0.32, -0.25, 0.80, 1.42);  // arms, 3 cm from the torso
  part(0.25, 0.32, 0.80, 1.42);
  part(-0.17, -0.03, 0.0, 0.85);  // legs, 6 cm apart
  part(0.03, 0.17, 0.0, 0.85);
  cv::circle(mask, cv::Point2d(u(0.0), v(1.58)), static_cast<int>(kFocalPx * 0.11 / distance_m),
             1.0, cv::FILLED);
  return mask;
}

// The person's box: the silhouette's bounding box, clipped to the image.
core::Box BoxOf(const cv::Mat& silhouette) {
  cv::Mat mask8;
  silhouette.convertTo(mask8, CV_8U);
  const cv::Rect r = cv::boundingRect(mask8);
  return {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.width),
          static_cast<float>(r.height)};
}

struct StereoPair {
  cv::Mat left, right;  // 8-bit grey
  core::Box box;        // of the person in the left image
};

// Left sees the person over the wall. A point at left column x with
// disparity d appears at x - d in the right image, so right(x) = person(x +
// d_person) where the shifted silhouette covers x, else wall(x + d_wall):
// occlusions come out right by construction.
StereoPair RenderPair(double person_m, double lateral_m, double wall_m, cv::RNG& rng) {
  const cv::Size size(kWidth, kHeight);
  const cv::Mat wall = Texture(size + cv::Size(64, 0), rng),
                body = Texture(size + cv::Size(64, 0), rng);
  const cv::Mat silhouette = Silhouette(person_m, lateral_m);
  // out(x, y) = image(x + disparity, y), sub-pixel.
  auto shifted = [&](const cv::Mat& image, double disparity_px, int interpolation) {
    const cv::Matx23d shift(1.0, 0.0, disparity_px, 0.0, 1.0, 0.0);
    cv::Mat out;
    cv::warpAffine(image, out, shift, size, interpolation | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    return out;
  };
  auto compose = [&](double person_disparity, double wall_disparity) {
    const cv::Mat inside = shifted(silhouette, person_disparity, cv::INTER_LINEAR);
    const cv::Mat person = shifted(body, person_disparity, cv::INTER_CUBIC);
    const cv::Mat background = shifted(wall, wall_disparity, cv::INTER_CUBIC);
    cv::Mat image = person.mul(inside) + background.mul(1.0 - inside);
    cv::Mat sensor_noise(size, CV_32FC1);
    rng.fill(sensor_noise, cv::RNG::NORMAL, 0.0, 2.0);  // [grey levels]
    cv::Mat out;
    cv::Mat(image + sensor_noise).convertTo(out, CV_8U);
    return out;
  };
  const double fb = kFocalPx * kBaselineM;
  return {compose(0.0, 0.0), compose(fb / person_m, fb / wall_m), BoxOf(silhouette)};
}

StereoCalibration SyntheticRig() {
  const auto path = std::filesystem::path(PMF_FOLLOW_LABELS_DIR) / "synthetic_rig.yaml";
  auto calibration = StereoCalibration::Load(path);
  EXPECT_TRUE(calibration.ok()) << calibration.status();
  return calibration.ok() ? *calibration : StereoCalibration{};
}

struct Case {
  double distance_m, lateral_m;
};

// Issue acceptance: the distance within 3% at 1.5 m and 3.0 m, where the
// disparities are whole pixels (32, 16 px); also fractional disparities
// (1.8 m: 26.7 px, 2.2 m: 21.8 px, 2.7 m: 17.8 px, 3.5 m: 13.7 px) where
// SGBM's sub-pixel fit is biased towards whole pixels, and 4.0 m (12 px,
// 2.4 px from the wall's 9.6 px). The wall at 5 m is inside the trusted
// depth range, so it is in the depth map and LocatePerson has to tell it
// from the person.
TEST(PersonDepthSyntheticTest, DistanceWithinThreePercent) {
  const auto stereo = StereoDepth::Create(SyntheticRig(), {});
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  const CameraIntrinsics intrinsics = IntrinsicsFromMatrix((*stereo)->rectified_camera_matrix());
  constexpr double kWallM = 5.0;  // [m]
  cv::RNG rng(20240601);
  double worst = 0.0;
  for (const Case c :
       {Case{1.5, 0.0}, Case{3.0, 0.0}, Case{1.8, 0.0}, Case{2.2, 0.0}, Case{2.7, 0.0},
        Case{3.5, 0.0}, Case{4.0, 0.0}, Case{3.0, 0.6}, Case{1.5, -0.4}}) {
    const StereoPair pair = RenderPair(c.distance_m, c.lateral_m, kWallM, rng);
    const auto depth = (*stereo)->Depth(pair.left, pair.right);
    ASSERT_TRUE(depth.ok()) << depth.status();
    const auto location = LocatePerson(*depth, pair.box, intrinsics, {});
    ASSERT_TRUE(location.ok()) << location.status();
    const double error = (location->x_m - c.distance_m) / c.distance_m;
    worst = std::max(worst, std::abs(error));
    const double expected_y = -c.lateral_m;  // right of the camera is -y
    std::printf(
        "person at %.1f m, %+.1f m right: x %.3f m (%+.2f%%), y %+.3f m, bearing %+.3f "
        "rad, %d depth px\n",
        c.distance_m, c.lateral_m, location->x_m, 100 * error, location->y_m, location->bearing_rad,
        location->depth_pixels);
    EXPECT_LT(std::abs(error), 0.03) << c.distance_m << " m";
    const double range_m = std::hypot(c.distance_m, c.lateral_m);
    EXPECT_LT(std::abs(location->distance_m - range_m) / range_m, 0.03);
    EXPECT_NEAR(location->y_m, expected_y, 0.03 * c.distance_m + 0.02);
    if (c.lateral_m != 0.0) {
      EXPECT_EQ(location->y_m<0.0, c.lateral_m> 0.0) << "y must be negative right of centre";
      EXPECT_EQ(location->bearing_rad<0.0, c.lateral_m> 0.0);
    }
  }
  std::printf("worst distance error %.2f%%\n", 100 * worst);
}

// The paper's model foreground (section 3.2): depth 1 +- 0.5 m of a person
// turning 1 m in front of the camera is the person, not the wall.
TEST(PersonDepthSyntheticTest, ForegroundMaskIsThePerson) {
  const auto stereo = StereoDepth::Create(SyntheticRig(), {});
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  cv::RNG rng(7);
  const StereoPair pair = RenderPair(/*person_m=*/1.0, /*lateral_m=*/0.1, /*wall_m=*/3.0, rng);
  const auto depth = (*stereo)->Depth(pair.left, pair.right);
  ASSERT_TRUE(depth.ok()) << depth.status();
  const cv::Mat mask = ForegroundMask(*depth, 1.0, 0.5);
  ASSERT_EQ(mask.size(), depth->size());
  cv::Mat person;
  Silhouette(1.0, 0.1).convertTo(person, CV_8U, 255.0);
  // Only where SGBM can answer: right of the blind band of num_disparities.
  const cv::Rect seen(StereoDepthConfig{}.num_disparities, 0, kWidth - 64, kHeight);
  const double in_both = cv::countNonZero(mask(seen) & person(seen));
  const double precision = in_both / cv::countNonZero(mask(seen));
  const double recall = in_both / cv::countNonZero(person(seen));
  std::printf("foreground at 1 m: precision %.1f%%, recall %.1f%%\n", 100 * precision,
              100 * recall);
  // Measured: precision 98.1%, recall 98.1%.
  EXPECT_GT(precision, 0.95);
  EXPECT_GT(recall, 0.85);
}

}  // namespace
}  // namespace pmf::follow
