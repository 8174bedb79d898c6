#include "pmf/geometry/camera.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace pmf::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(CameraModelTest, DefaultFieldOfViewIsPeppers) {
  EXPECT_NEAR(CameraModel().horizontal_fov_rad, 57.2 * kPi / 180.0, 1e-12);
}

TEST(CameraModelTest, FocalLengthSeesTheHalfWidthAtTheHalfAngle) {
  const CameraModel camera{/*image_width=*/640, /*image_height=*/480, DegToRad(57.2)};
  // 320 / tan(28.6 deg) = 586.9 px.
  EXPECT_NEAR(camera.FocalLengthPx(), 586.92, 0.01);
  const CameraModel ninety{/*image_width=*/1000, /*image_height=*/800, kPi / 2.0};
  EXPECT_NEAR(ninety.FocalLengthPx(), 500.0, 1e-9);  // tan(45 deg) = 1
}

TEST(CameraModelTest, BearingIsPositiveOnTheImageLeft) {
  const CameraModel camera{640, 480, DegToRad(57.2)};
  EXPECT_NEAR(camera.BearingRad(/*x_px=*/320.0), 0.0, 1e-12);
  EXPECT_NEAR(camera.BearingRad(/*x_px=*/0.0), DegToRad(28.6), 1e-12);
  EXPECT_NEAR(camera.BearingRad(/*x_px=*/640.0), -DegToRad(28.6), 1e-12);
  EXPECT_GT(camera.BearingRad(100.0), 0.0);
  EXPECT_LT(camera.BearingRad(500.0), 0.0);
}

TEST(CameraModelTest, ValidateRejectsBadSizesAndFieldsOfView) {
  EXPECT_TRUE((CameraModel{640, 480}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, 0}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, 480, 1.0, -1.0}).Validate().ok());  // below the floor
  EXPECT_FALSE((CameraModel{0, 480}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, -1}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, 480, 0.0}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, 480, kPi}).Validate().ok());
  EXPECT_FALSE((CameraModel{640, 480, std::nan("")}).Validate().ok());
  EXPECT_EQ((CameraModel{0, 480}).Validate().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::geometry
