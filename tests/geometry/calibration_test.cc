#include "pmf/geometry/calibration.h"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/geometry/position.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;

// The calibration person at every metre as Pepper's 640x480 camera sees them:
// at 1 m neither the nose nor the knees are in the image.
std::vector<CalibrationSample> SkeletonsAtEachMetre() {
  std::vector<CalibrationSample> samples;
  for (int d = 1; d <= 8; ++d) {
    samples.push_back({static_cast<double>(d), Project(PepperCamera(), FacingCameraAt(d, 0.0))});
  }
  return samples;
}

TEST(BuildProfileTest, ProfileFromProjectedSkeletonsRecoversDistances) {
  const core::StatusOr<CalibrationProfile> profile =
      BuildProfile(SkeletonsAtEachMetre(), 640, DegToRad(57.2));
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->image_width(), 640);
  EXPECT_EQ(profile->distances_m().size(), 8u);
  EXPECT_FALSE(profile->length_px(Limb::kLeftThigh, 0).has_value());
  EXPECT_FALSE(profile->length_px(Limb::kNeckToNose, 0).has_value());
  EXPECT_TRUE(profile->length_px(Limb::kNeckToNose, 1).has_value());
  for (double d : {1.0, 1.2, 1.4, 1.7, 2.5, 3.0, 4.75, 6.2, 7.5, 8.0}) {
    for (double bearing_deg : {-20.0, 0.0, 15.0}) {
      const auto position =
          EstimatePosition(Project(PepperCamera(), FacingCameraAt(d, DegToRad(bearing_deg))),
                           *profile, PepperCamera(), PositionConfig());
      ASSERT_TRUE(position.has_value()) << d;
      EXPECT_NEAR(position->distance, d, 0.03 * d) << d << " m " << bearing_deg << " deg";
      EXPECT_NEAR(position->bearing, DegToRad(bearing_deg), 0.005) << d << " m " << bearing_deg;
    }
  }
}

TEST(BuildProfileTest, AveragesSamplesAtTheSameDistance) {
  core::Person near;
  near.at(KeypointId::kRightHip) = {0.0f, 0.0f, 0.9f};
  near.at(KeypointId::kRightKnee) = {0.0f, 100.0f, 0.9f};
  core::Person far = near;
  far.at(KeypointId::kRightKnee).y = 110.0f;
  core::Person unseen = near;
  unseen.at(KeypointId::kRightKnee).score = 0.0f;  // does not count toward the mean
  const core::StatusOr<CalibrationProfile> profile = BuildProfile(
      {{/*distance_m=*/2.0, near}, {2.0, far}, {2.0, unseen}, {/*distance_m=*/4.0, unseen}}, 1280,
      DegToRad(57.2));
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->distances_m(), (std::vector<double>{2.0, 4.0}));
  EXPECT_NEAR(*profile->length_px(Limb::kRightThigh, 0), 105.0, 1e-4);
  EXPECT_FALSE(profile->length_px(Limb::kRightThigh, 1).has_value());
  EXPECT_FALSE(profile->length_px(Limb::kLeftThigh, 0).has_value());
}

TEST(BuildProfileTest, RejectsBadInput) {
  const core::Person person = Project(PepperCamera(), FacingCameraAt(3.0, 0.0));
  EXPECT_EQ(BuildProfile({}, 640, 1.0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildProfile({{-1.0, person}}, 640, 1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildProfile({{std::nan(""), person}}, 640, 1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildProfile({{3.0, person}}, 0, 1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildProfile({{3.0, person}}, 640, 0.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildProfile({{3.0, core::Person()}}, 640, 1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// The profile: left_thigh 69 px at 2.6 m and 99 px at 3 m.
TEST(LimbsNotShrinkingWithDistanceTest, FindsALimbLongerFartherAway) {
  auto profile = CalibrationProfile::Create(640, DegToRad(57.2), {2.0, 2.6, 3.0, 4.0});
  ASSERT_TRUE(profile.ok()) << profile.status();
  for (auto [d, px] : {std::pair{0, 120.0}, {1, 92.0}, {2, 80.0}, {3, 60.0}}) {
    ASSERT_TRUE(profile->SetLength(Limb::kRightThigh, d, px).ok());
  }
  ASSERT_TRUE(profile->SetLength(Limb::kLeftThigh, 0, 110.0).ok());
  ASSERT_TRUE(profile->SetLength(Limb::kLeftThigh, 1, 69.0).ok());
  ASSERT_TRUE(profile->SetLength(Limb::kLeftThigh, 2, 99.0).ok());
  // Not measured at 4 m; 8 m would be the next: equal length does not shrink either.
  ASSERT_TRUE(profile->SetLength(Limb::kLeftCalf, 0, 100.0).ok());
  ASSERT_TRUE(profile->SetLength(Limb::kLeftCalf, 3, 100.0).ok());

  const std::vector<LimbGrowth> growths = LimbsNotShrinkingWithDistance(*profile);
  ASSERT_EQ(growths.size(), 2u);
  EXPECT_EQ(growths[0].limb, Limb::kLeftThigh);
  EXPECT_DOUBLE_EQ(growths[0].near_m, 2.6);
  EXPECT_DOUBLE_EQ(growths[0].near_px, 69.0);
  EXPECT_DOUBLE_EQ(growths[0].far_m, 3.0);
  EXPECT_DOUBLE_EQ(growths[0].far_px, 99.0);
  EXPECT_EQ(growths[1].limb, Limb::kLeftCalf);
  EXPECT_DOUBLE_EQ(growths[1].near_m, 2.0);
  EXPECT_DOUBLE_EQ(growths[1].far_m, 4.0);
  EXPECT_TRUE(LimbsNotShrinkingWithDistance(*BuildProfile(SkeletonsAtEachMetre(), 640,
                                                          DegToRad(57.2)))
                  .empty());
}

TEST(LargestPersonIndexTest, PicksTheLargestBox) {
  std::vector<core::Person> people(3);
  people[0].bbox = {0, 0, 10, 50};
  people[1].bbox = {0, 0, 30, 40};
  people[2].bbox = {0, 0, 40, 20};
  EXPECT_EQ(LargestPersonIndex(people), 1u);
  EXPECT_FALSE(LargestPersonIndex({}).has_value());
}

}  // namespace
}  // namespace pmf::geometry
