#include "pmf/geometry/calibration_profile.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace pmf::geometry {
namespace {

using ::testing::HasSubstr;

constexpr char kExample[] =
    "# A hand-written profile.\n"
    "image_width,1280\n"
    "horizontal_fov_deg,57.2\n"
    "\n"
    "limb,1m,2m,3m\n"
    "right_flank,,365.38,234.79\n"
    "  left_shoulder , 151.80 , - , 81.02 \n"
    "R_Thigh,300,259.12,185.02\n";

CalibrationProfile Parse(const std::string& text) {
  core::StatusOr<CalibrationProfile> profile = ParseProfile(text);
  EXPECT_TRUE(profile.ok()) << profile.status();
  return profile.ok() ? *profile : CalibrationProfile();
}

// A pinhole profile: every limb `length_at_1m_px / d` at 1..8 m.
CalibrationProfile PinholeProfile(double length_at_1m_px) {
  CalibrationProfile profile =
      *CalibrationProfile::Create(640, DegToRad(57.2), {1, 2, 3, 4, 5, 6, 7, 8});
  for (Limb limb : AllLimbs()) {
    for (std::size_t i = 0; i < 8; ++i) {
      EXPECT_TRUE(profile.SetLength(limb, i, length_at_1m_px / (i + 1.0)).ok());
    }
  }
  return profile;
}

std::string ErrorOf(const std::string& text) {
  const core::StatusOr<CalibrationProfile> profile = ParseProfile(text);
  EXPECT_FALSE(profile.ok());
  EXPECT_EQ(profile.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(profile.status().message());
}

TEST(CalibrationProfileTest, ParsesTheDocumentedFormat) {
  const CalibrationProfile profile = Parse(kExample);
  EXPECT_EQ(profile.image_width(), 1280);
  EXPECT_NEAR(profile.horizontal_fov_rad(), DegToRad(57.2), 1e-12);
  EXPECT_EQ(profile.distances_m(), (std::vector<double>{1, 2, 3}));
  EXPECT_FALSE(profile.length_px(Limb::kRightFlank, 0).has_value());  // empty field
  EXPECT_NEAR(*profile.length_px(Limb::kRightFlank, 2), 234.79, 1e-9);
  EXPECT_NEAR(*profile.length_px(Limb::kLeftShoulder, 0), 151.80, 1e-9);  // blanks trimmed
  EXPECT_FALSE(profile.length_px(Limb::kLeftShoulder, 1).has_value());    // '-'
  EXPECT_NEAR(*profile.length_px(Limb::kRightThigh, 0), 300.0, 1e-9);     // original name
  EXPECT_FALSE(profile.HasLimb(Limb::kLeftCalf));                         // no row
  EXPECT_FALSE(profile.length_px(Limb::kRightFlank, 3).has_value());      // out of range
}

TEST(CalibrationProfileTest, AcceptsWindowsLineEndsAndFractionalDistances) {
  const CalibrationProfile profile =
      Parse("image_width,640\r\nhorizontal_fov_deg,60\r\nlimb,1.5m,2.25\r\nneck_to_nose,80,-\r\n");
  EXPECT_EQ(profile.distances_m(), (std::vector<double>{1.5, 2.25}));
  EXPECT_NEAR(*profile.length_px(Limb::kNeckToNose, 0), 80.0, 1e-9);
}

TEST(CalibrationProfileTest, ErrorsNameTheLine) {
  const std::string head = "image_width,640\nhorizontal_fov_deg,57.2\nlimb,1m,2m\n";  // lines 1-3
  EXPECT_THAT(ErrorOf(head + "right_flnak,1,2\n"), HasSubstr("line 4: unknown limb 'right_flnak'"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,abc\n"), HasSubstr("line 4: length 'abc'"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,-3\n"), HasSubstr("line 4:"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,0\n"), HasSubstr("line 4:"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,inf\n"), HasSubstr("line 4:"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1\n"),
              HasSubstr("line 4: limb 'right_flank' has 1 values"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,2,3\n"), HasSubstr("line 4:"));
  EXPECT_THAT(ErrorOf(head + "right_flank,1,2\n#\nright_flank,3,4\n"),
              HasSubstr("line 6: limb 'right_flank' given twice"));
  EXPECT_THAT(ErrorOf(head + "limb,1m\n"), HasSubstr("line 4: second 'limb' header"));
  EXPECT_THAT(ErrorOf("image_width,640\nhorizontal_fov_deg,57.2\nlimb,2m,1m\n"),
              HasSubstr("line 3: distances must be strictly increasing"));
  EXPECT_THAT(ErrorOf("image_width,640\nhorizontal_fov_deg,57.2\nlimb,1m,xm\n"),
              HasSubstr("line 3: distance 'xm'"));
  EXPECT_THAT(ErrorOf("image_width,640\nhorizontal_fov_deg,57.2\nlimb\n"),
              HasSubstr("line 3: the 'limb' header lists no distance"));
  EXPECT_THAT(ErrorOf("# c\nright_flank,1\n"), HasSubstr("line 2: limb row before"));
  EXPECT_THAT(ErrorOf("image_width,-640\n"), HasSubstr("line 1: expected 'image_width,<pixels>'"));
  EXPECT_THAT(ErrorOf("image_width,640.5\n"), HasSubstr("line 1:"));
  EXPECT_THAT(ErrorOf("image_width,640\nimage_width,640\n"),
              HasSubstr("line 2: image_width given"));
  EXPECT_THAT(ErrorOf("horizontal_fov_deg,180\n"),
              HasSubstr("line 1: expected 'horizontal_fov_deg"));
  EXPECT_THAT(ErrorOf("horizontal_fov_deg,57.2\nlimb,1m\n"), HasSubstr("missing the 'image_width"));
  EXPECT_THAT(ErrorOf("image_width,640\nlimb,1m\n"), HasSubstr("missing the 'horizontal_fov_deg"));
  EXPECT_THAT(ErrorOf("image_width,640\nhorizontal_fov_deg,57.2\n"),
              HasSubstr("missing the 'limb"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("missing"));
}

TEST(CalibrationProfileTest, SerializeRoundTrips) {
  const CalibrationProfile profile = Parse(kExample);
  const std::string text = SerializeProfile(profile, "built by a test\nsecond line");
  EXPECT_THAT(text, HasSubstr("# built by a test\n# second line\n"));
  EXPECT_THAT(text, HasSubstr("limb,1m,2m,3m\n"));
  EXPECT_THAT(text, HasSubstr("right_flank,-,365.38,234.79\n"));
  const CalibrationProfile back = Parse(text);
  EXPECT_EQ(back.image_width(), profile.image_width());
  EXPECT_NEAR(back.horizontal_fov_rad(), profile.horizontal_fov_rad(), 1e-9);
  EXPECT_EQ(back.distances_m(), profile.distances_m());
  for (Limb limb : AllLimbs()) {
    for (std::size_t i = 0; i < 3; ++i) {
      ASSERT_EQ(back.length_px(limb, i).has_value(), profile.length_px(limb, i).has_value());
      if (profile.length_px(limb, i)) {
        EXPECT_NEAR(*back.length_px(limb, i), *profile.length_px(limb, i), 0.005);
      }
    }
  }
}

TEST(CalibrationProfileTest, LoadsTheOriginalTableAndNamesThePathOnErrors) {
  const core::StatusOr<CalibrationProfile> original =
      LoadProfile(PMF_GEOMETRY_TEST_DATA "/calibration-original.csv");
  ASSERT_TRUE(original.ok()) << original.status();
  EXPECT_EQ(original->image_width(), 1280);
  EXPECT_EQ(original->distances_m().size(), 8u);
  EXPECT_NEAR(*original->length_px(Limb::kLeftEyeToEar, 7), 3.61, 1e-9);
  EXPECT_FALSE(original->length_px(Limb::kRightCalf, 1).has_value());  // "2 m has no calves"

  const core::StatusOr<CalibrationProfile> missing = LoadProfile("/nonexistent/profile.txt");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("/nonexistent/profile.txt"));

  const std::string path = ::testing::TempDir() + "/bad_profile.txt";
  std::FILE* file = std::fopen(path.c_str(), "w");
  ASSERT_NE(file, nullptr);
  std::fputs("image_width,640\nbogus,1\n", file);
  std::fclose(file);
  const core::StatusOr<CalibrationProfile> bad = LoadProfile(path);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr(path + ": line 2:"));
}

TEST(CalibrationProfileTest, CreateRejectsBadDistances) {
  EXPECT_FALSE(CalibrationProfile::Create(640, 1.0, {}).ok());
  EXPECT_FALSE(CalibrationProfile::Create(640, 1.0, {0.0, 1.0}).ok());
  EXPECT_FALSE(CalibrationProfile::Create(640, 1.0, {2.0, 2.0}).ok());
  EXPECT_FALSE(CalibrationProfile::Create(0, 1.0, {1.0}).ok());
  EXPECT_FALSE(CalibrationProfile::Create(640, 4.0, {1.0}).ok());
  CalibrationProfile profile = *CalibrationProfile::Create(640, 1.0, {1.0});
  EXPECT_EQ(profile.SetLength(Limb::kRightArm, 1, 10.0).code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(profile.SetLength(Limb::kRightArm, 0, -1.0).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(profile.empty());
  EXPECT_TRUE(profile.SetLength(Limb::kRightArm, 0, 10.0).ok());
  EXPECT_FALSE(profile.empty());
  profile.ClearLength(Limb::kRightArm, 0);
  EXPECT_TRUE(profile.empty());
}

TEST(CalibrationProfileTest, ScalesWithImageWidthAndFocalLength) {
  const CalibrationProfile profile = Parse(kExample);  // 1280 px, 57.2 deg
  const CalibrationProfile half = ScaleProfile(profile, {640, 480, DegToRad(57.2)});
  EXPECT_EQ(half.image_width(), 640);
  EXPECT_NEAR(*half.length_px(Limb::kRightFlank, 2), 234.79 / 2.0, 1e-9);
  EXPECT_FALSE(half.length_px(Limb::kRightFlank, 0).has_value());

  // Same width, 90 deg: f goes from 640/tan(28.6 deg) to 640/tan(45 deg).
  const CalibrationProfile wide = ScaleProfile(profile, {1280, 960, DegToRad(90.0)});
  const double ratio = std::tan(DegToRad(28.6)) / std::tan(DegToRad(45.0));
  EXPECT_NEAR(*wide.length_px(Limb::kRightFlank, 2), 234.79 * ratio, 1e-9);
  EXPECT_NEAR(wide.horizontal_fov_rad(), DegToRad(90.0), 1e-12);

  // An invalid camera leaves the profile as it was.
  EXPECT_EQ(ScaleProfile(profile, {0, 0}).image_width(), 1280);
  // The image height is not needed to scale.
  EXPECT_EQ(ScaleProfile(profile, {640, 0}).image_width(), 640);
}

TEST(CalibrationProfileTest, ExpectedLengthInterpolatesOnInverseLengthAndExtrapolatesByPinhole) {
  CalibrationProfile profile = *CalibrationProfile::Create(640, 1.0, {1, 2, 3, 4});
  ASSERT_TRUE(profile.SetLength(Limb::kRightArm, 1, 100.0).ok());  // 2 m
  ASSERT_TRUE(profile.SetLength(Limb::kRightArm, 3, 50.0).ok());   // 4 m
  EXPECT_NEAR(*profile.ExpectedLengthPx(Limb::kRightArm, 2.0), 100.0, 1e-9);
  // Pinhole data (200/d): 3 m between 2 and 4 m is 66.67 px on 1/length
  // (length interpolation would say 75).
  EXPECT_NEAR(*profile.ExpectedLengthPx(Limb::kRightArm, 3.0), 200.0 / 3.0, 1e-9);
  EXPECT_NEAR(*profile.ExpectedLengthPx(Limb::kRightArm, 1.0), 200.0, 1e-9);  // nearer than 2 m
  EXPECT_NEAR(*profile.ExpectedLengthPx(Limb::kRightArm, 8.0), 25.0, 1e-9);   // beyond 4 m
  EXPECT_FALSE(profile.ExpectedLengthPx(Limb::kLeftArm, 3.0).has_value());
  EXPECT_FALSE(profile.ExpectedLengthPx(Limb::kRightArm, 0.0).has_value());
}

TEST(CalibrationProfileTest, DistanceForLengthIsExactForAPinholeAndExtrapolates) {
  const CalibrationProfile profile = PinholeProfile(/*length_at_1m_px=*/400.0);
  for (double d : {1.0, 1.5, 2.0, 3.3, 5.75, 8.0, 0.6, 12.0}) {
    const auto estimated = profile.DistanceForLength(Limb::kRightThigh, 400.0 / d,
                                                     DistanceInterpolation::kInverseLength);
    ASSERT_TRUE(estimated.has_value());
    EXPECT_NEAR(*estimated, d, 1e-9 * d) << d;
  }
  EXPECT_FALSE(profile.DistanceForLength(Limb::kRightThigh, 0.0, DistanceInterpolation::kLength));
  EXPECT_FALSE(
      profile.DistanceForLength(Limb::kRightThigh, std::nan(""), DistanceInterpolation::kLength));
}

TEST(CalibrationProfileTest, DistanceForLengthUsesTheNearestBracketOfNoisyData) {
  // The original table's R_Shoulder from 5 m: 47, 32, 37, 31 px (not monotonic).
  CalibrationProfile profile = *CalibrationProfile::Create(1280, DegToRad(57.2), {5, 6, 7, 8});
  const double lengths[] = {47.0, 32.0, 37.0, 31.0};
  for (std::size_t i = 0; i < 4; ++i)
    ASSERT_TRUE(profile.SetLength(Limb::kRightShoulder, i, lengths[i]).ok());
  // 34 px lies in 5-6, 6-7 and 7-8 m; the nearest pair (5-6 m) wins.
  const double d =
      *profile.DistanceForLength(Limb::kRightShoulder, 34.0, DistanceInterpolation::kInverseLength);
  EXPECT_GT(d, 5.0);
  EXPECT_LT(d, 6.0);
  // 30 px is shorter than every value: pinhole from the shortest (31 px at 8 m).
  EXPECT_NEAR(
      *profile.DistanceForLength(Limb::kRightShoulder, 30.0, DistanceInterpolation::kInverseLength),
      8.0 * 31.0 / 30.0, 1e-9);
  // 94 px is longer than every value: pinhole from the longest (47 px at 5 m).
  EXPECT_NEAR(
      *profile.DistanceForLength(Limb::kRightShoulder, 94.0, DistanceInterpolation::kInverseLength),
      2.5, 1e-9);
}

// reference.md 3.2 asks to choose between interpolating on length (the paper)
// and on 1/length (pinhole geometry) and to test the choice: between the
// calibrated metres of a pinhole-projected skeleton, 1/length is exact and
// length overestimates the distance by up to 11% (at 1.5 m).
TEST(CalibrationProfileTest, InverseLengthInterpolationBeatsLengthInterpolation) {
  const CalibrationProfile profile = PinholeProfile(/*length_at_1m_px=*/250.0);
  double worst_inverse = 0.0;
  double worst_length = 0.0;
  std::printf("distance [m]  error 1/length [%%]  error length [%%]\n");
  for (double d = 1.25; d < 8.0; d += 0.25) {
    const double length_px = 250.0 / d;
    const double inverse = *profile.DistanceForLength(Limb::kLeftFlank, length_px,
                                                      DistanceInterpolation::kInverseLength);
    const double linear =
        *profile.DistanceForLength(Limb::kLeftFlank, length_px, DistanceInterpolation::kLength);
    const double error_inverse = std::abs(inverse - d) / d;
    const double error_length = std::abs(linear - d) / d;
    std::printf("%12.2f  %18.4f  %16.2f\n", d, 100.0 * error_inverse, 100.0 * error_length);
    worst_inverse = std::max(worst_inverse, error_inverse);
    worst_length = std::max(worst_length, error_length);
  }
  EXPECT_LT(worst_inverse, 1e-9);
  EXPECT_GT(worst_length, 0.10);
  EXPECT_NEAR(
      *profile.DistanceForLength(Limb::kLeftFlank, 250.0 / 1.5, DistanceInterpolation::kLength),
      1.0 + 2.0 / 3.0, 1e-9);
}

}  // namespace
}  // namespace pmf::geometry
