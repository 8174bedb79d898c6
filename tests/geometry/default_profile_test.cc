#include "pmf/geometry/default_profile.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/geometry/calibration_profile.h"

namespace pmf::geometry {
namespace {

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Body limbs lie in the frontal plane: exactly f * L / d. The nose and eyes
// are in front of it and above Pepper's camera, so perspective changes their
// lengths, most at 1 m (neck_to_nose longer, nose_to_eye shorter).
TEST(DefaultProfileTest, IsTheAverageAdultThroughThePinhole) {
  const CameraModel camera{640, 480, DegToRad(57.2), kPepperCameraHeightM};
  const CalibrationProfile profile = DefaultProfile(camera);
  EXPECT_EQ(profile.image_width(), 640);
  EXPECT_EQ(profile.distances_m(), (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
  for (Limb limb : AllLimbs()) {
    for (std::size_t i = 0; i < 8; ++i) {
      ASSERT_TRUE(profile.length_px(limb, i).has_value()) << LimbName(limb);
      const double frontal = camera.FocalLengthPx() * AverageAdultLimbLengthM(limb) / (i + 1.0);
      if (IsFaceLimb(limb) || limb == Limb::kNeckToNose) {
        // Up to +57% (eye_to_ear at 1 m, where the eyes are 0.44 m above the
        // camera and 8 cm nearer than the ears); within 25% from 2 m.
        const double tolerance = i == 0 ? 0.6 : 0.25;
        EXPECT_NEAR(*profile.length_px(limb, i), frontal, tolerance * frontal) << LimbName(limb);
      } else {
        EXPECT_NEAR(*profile.length_px(limb, i), frontal, 1e-4 * frontal) << LimbName(limb);
      }
    }
  }
  const double neck_to_nose_3m = *profile.length_px(Limb::kNeckToNose, 2);
  std::printf("neck_to_nose at 3 m: %.2f px, frontal %.2f px\n", neck_to_nose_3m,
              camera.FocalLengthPx() * AverageAdultLimbLengthM(Limb::kNeckToNose) / 3.0);
  // 0.818 H - 0.530 H down and 0.09 m across: 0.498 m from neck to hip.
  EXPECT_NEAR(AverageAdultLimbLengthM(Limb::kRightFlank), 0.498, 0.001);
  EXPECT_NEAR(AverageAdultLimbLengthM(Limb::kLeftThigh), 0.245 * kAverageAdultStatureM, 1e-9);
  EXPECT_NEAR(AverageAdultLimbLengthM(Limb::kRightShoulder), 0.259 * kAverageAdultStatureM / 2,
              1e-9);
}

TEST(DefaultProfileTest, ScalesLikeTheCamera) {
  const CalibrationProfile narrow = DefaultProfile({640, 480, DegToRad(57.2)});
  const CalibrationProfile wide = DefaultProfile({1280, 960, DegToRad(57.2)});
  const CalibrationProfile scaled = ScaleProfile(narrow, {1280, 960, DegToRad(57.2)});
  for (Limb limb : {Limb::kRightArm, Limb::kNeckToNose, Limb::kLeftEyeToEar}) {
    const double expected = *wide.length_px(limb, 2);
    EXPECT_NEAR(*narrow.length_px(limb, 2), expected / 2.0, 1e-4 * expected);
    EXPECT_NEAR(*scaled.length_px(limb, 2), expected, 1e-4 * expected);
  }
  EXPECT_TRUE(DefaultProfile({0, 0}).empty());
}

// The default (pmf's average adult, MoveNet keypoints) against the original
// table (one person measured with OpenPose at 1280 px, Pepper's 57.2 deg).
// Printed per limb: default / original at each distance the original
// measured, and the median. Body limbs must agree within [0.75, 1.25]: one
// measured person against an average, and two pose networks placing joints
// differently. neck_to_nose is the exception, checked in [0.5, 0.8]: the
// original's nose sits 0.27 m above its neck (107 px at 3 m, f = 1174 px),
// an adult's nose tip ~0.16 m above the shoulder-joint line (0.912 H vs
// 0.818 H; 0.17 m with Pepper's perspective at 3 m); MoveNet's neck is its
// shoulders' midpoint, so pmf keeps the anatomical value. Face limbs are
// printed only: a few pixels, noisy beyond 3 m.
TEST(DefaultProfileTest, AgreesWithTheOriginalTable) {
  const core::StatusOr<CalibrationProfile> original =
      LoadProfile(PMF_GEOMETRY_TEST_DATA "/calibration-original.csv");
  ASSERT_TRUE(original.ok()) << original.status();
  const CalibrationProfile profile =
      DefaultProfile({original->image_width(), 960, original->horizontal_fov_rad()});
  std::printf("%-18s", "limb");
  for (double d : original->distances_m()) std::printf(" %5.0fm", d);
  std::printf("  median\n");
  for (Limb limb : AllLimbs()) {
    std::vector<double> ratios;
    std::printf("%-18s", std::string(LimbName(limb)).c_str());
    for (std::size_t i = 0; i < original->distances_m().size(); ++i) {
      const auto measured = original->length_px(limb, i);
      if (!measured) {
        std::printf(" %6s", "-");
        continue;
      }
      const double ratio = *profile.ExpectedLengthPx(limb, original->distances_m()[i]) / *measured;
      ratios.push_back(ratio);
      std::printf(" %6.2f", ratio);
    }
    ASSERT_FALSE(ratios.empty());
    const double median = Median(ratios);
    std::printf("  %6.2f\n", median);
    if (IsFaceLimb(limb)) continue;
    if (limb == Limb::kNeckToNose) {
      EXPECT_GE(median, 0.5);
      EXPECT_LE(median, 0.8);
    } else {
      EXPECT_GE(median, 0.75) << LimbName(limb);
      EXPECT_LE(median, 1.25) << LimbName(limb);
    }
  }
}

}  // namespace
}  // namespace pmf::geometry
