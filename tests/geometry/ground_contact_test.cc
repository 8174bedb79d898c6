// The ground contact distance (ground_contact.h) on skeletons projected
// through the pinhole camera, level and pitched.
#include "pmf/geometry/ground_contact.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pmf/geometry/default_profile.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;

CameraModel Pitched(double pitch_deg) {
  CameraModel camera = PepperCamera();
  camera.pitch_rad = DegToRad(pitch_deg);
  return camera;
}

TEST(LevelledTest, UndoesThePitchOfAProjection) {
  const CameraModel level = PepperCamera();
  const CameraModel pitched = Pitched(/*pitch_deg=*/12.0);
  const BodyPlacement placement = FacingCameraAt(/*distance_m=*/4.0, /*bearing_rad=*/0.3);
  const core::Person seen_level = Project(level, placement, {.clip_to_image = false});
  const core::Person seen_pitched = Project(pitched, placement, {.clip_to_image = false});
  const core::Person levelled = Levelled(seen_pitched, pitched);
  for (KeypointId id : {KeypointId::kNose, KeypointId::kLeftAnkle, KeypointId::kRightWrist}) {
    // [px] float keypoints: a few thousandths of a pixel.
    EXPECT_NEAR(levelled.at(id).x, seen_level.at(id).x, 0.01) << static_cast<int>(id);
    EXPECT_NEAR(levelled.at(id).y, seen_level.at(id).y, 0.01) << static_cast<int>(id);
  }
  // Pitched down, the same ankle is higher in the image.
  EXPECT_LT(seen_pitched.at(KeypointId::kLeftAnkle).y, seen_level.at(KeypointId::kLeftAnkle).y);
}

TEST(LevelledTest, LevelCameraLeavesThePersonAsItIs) {
  const core::Person person = Project(PepperCamera(), FacingCameraAt(3.0, 0.1));
  const core::Person levelled = Levelled(person, PepperCamera());
  EXPECT_EQ(levelled.at(KeypointId::kNose).y, person.at(KeypointId::kNose).y);
}

TEST(GroundContactTest, RecoversTheDistanceOfPeopleOfAnySize) {
  const CameraModel camera = PepperCamera();
  for (double stature_m : {1.50, 1.70, 1.95}) {
    for (double distance_m : {3.0, 5.0, 9.0}) {
      const core::Person person = Project(camera, FacingCameraAt(distance_m, /*bearing_rad=*/0.2),
                                          AdultOfStature(stature_m));
      const auto contact = EstimateGroundContact(person, camera, {});
      ASSERT_TRUE(contact.has_value()) << stature_m << " m tall at " << distance_m << " m";
      // The only size dependence is the ankle's height: 0.039 of stature, so
      // +-1 cm for 1.50-1.95 m, against the 1.08 m of camera above it.
      EXPECT_NEAR(contact->distance_m / distance_m, 1.0, 0.012)
          << stature_m << " m tall at " << distance_m << " m";
    }
  }
}

TEST(GroundContactTest, PitchedCameraIsLevelledFirst) {
  const CameraModel pitched = Pitched(/*pitch_deg=*/10.0);
  const core::Person person = Project(pitched, FacingCameraAt(6.0, 0.0));
  const auto contact = EstimateGroundContact(person, pitched, {});
  ASSERT_TRUE(contact.has_value());
  EXPECT_NEAR(contact->distance_m, 6.0, 0.01);  // [m]
  // Taken for level, the same image puts the feet 10 degrees too high: they
  // are 10.24 deg below the horizon, 0.24 deg below the pitched axis, so
  // 1.08 m / tan(0.24 deg) = 259 m.
  CameraModel ignored = pitched;
  ignored.pitch_rad = 0.0;
  const auto wrong = EstimateGroundContact(person, ignored, {});
  ASSERT_TRUE(wrong.has_value());
  EXPECT_GT(wrong->distance_m, 100.0);  // [m]
}

TEST(GroundContactTest, ErrorGrowsWithTheSquareOfTheDistance) {
  const CameraModel camera = PepperCamera();
  const auto near = EstimateGroundContact(Project(camera, FacingCameraAt(3.0, 0.0)), camera, {});
  const auto far = EstimateGroundContact(Project(camera, FacingCameraAt(9.0, 0.0)), camera, {});
  ASSERT_TRUE(near && far);
  // 3x the distance, 9x the sd times the horizon term's (1 + d^2) ratio:
  // 9 * hypot(2, 10.39) / hypot(2, 11.58) = 8.1 (d = 0.120 at 9 m, 0.361 at 3 m).
  EXPECT_NEAR(far->sd_m / near->sd_m, 8.1, 0.1);
  // At 5 m: 5^2 / (586.9 px * 1.084 m) * hypot(2 px, 586.9 px * 1.047 * 1 deg)
  // = 0.0393 m/px * 10.9 px = 0.43 m.
  const auto mid = EstimateGroundContact(Project(camera, FacingCameraAt(5.0, 0.0)), camera, {});
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->sd_m, 0.43, 0.01);
}

TEST(GroundContactTest, LowerAnkleIsTheFootOnTheFloor) {
  const CameraModel camera = PepperCamera();
  core::Person person = Project(camera, FacingCameraAt(5.0, 0.0));
  // A lifted left foot: 20 px higher in the image.
  person.at(KeypointId::kLeftAnkle).y -= 20.0f;
  const auto contact = EstimateGroundContact(person, camera, {});
  ASSERT_TRUE(contact.has_value());
  EXPECT_EQ(contact->ankle, KeypointId::kRightAnkle);
  EXPECT_NEAR(contact->distance_m, 5.0, 0.01);
}

TEST(GroundContactTest, NoAnkleInViewGivesNothing) {
  const CameraModel camera = PepperCamera();
  // At 2 m a level Pepper camera does not see the legs (the floor from 2.7 m).
  EXPECT_FALSE(EstimateGroundContact(Project(camera, FacingCameraAt(2.0, 0.0)), camera, {}));
  core::Person person = Project(camera, FacingCameraAt(5.0, 0.0));
  // Guessed ankles (legs behind a table) score below the threshold.
  person.at(KeypointId::kLeftAnkle).score = 0.2f;
  person.at(KeypointId::kRightAnkle).score = 0.2f;
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
  // An ankle placed beyond the image's bottom edge is no floor contact.
  person.at(KeypointId::kLeftAnkle) = {320.0f, 500.0f, 0.9f};
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
  // At the horizon row the distance would be unbounded.
  person.at(KeypointId::kLeftAnkle) = {320.0f, 240.5f, 0.9f};
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
  // NaN keypoints do not crash or pass.
  person.at(KeypointId::kLeftAnkle) = {std::nanf(""), std::nanf(""), 0.9f};
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
}

TEST(GroundContactTest, CameraBelowTheAnkleOrInvalidGivesNothing) {
  CameraModel camera = PepperCamera();
  const core::Person person = Project(camera, FacingCameraAt(5.0, 0.0));
  camera.height_m = 0.05;  // [m] below the 6.6 cm ankle
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
  camera = Pitched(/*pitch_deg=*/95.0);
  EXPECT_FALSE(EstimateGroundContact(person, camera, {}));
}

}  // namespace
}  // namespace pmf::geometry
