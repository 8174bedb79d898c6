#include "pmf/geometry/position.h"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>

#include <gtest/gtest.h>

#include "pmf/geometry/default_profile.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;

constexpr double kPi = std::numbers::pi;
// The tolerance for noise-free skeletons of the profile's own model.
constexpr double kDistanceTolerance = 0.03;

std::optional<Position> Estimate(const core::Person& person,
                                 const CameraModel& camera = PepperCamera()) {
  return EstimatePosition(person, DefaultProfile(camera), camera, PositionConfig());
}

bool AllFaceAndShouldersVisible(const core::Person& person) {
  for (KeypointId id :
       {KeypointId::kLeftEye, KeypointId::kRightEye, KeypointId::kLeftEar, KeypointId::kRightEar,
        KeypointId::kLeftShoulder, KeypointId::kRightShoulder}) {
    if (person.at(id).score <= 0.0f) return false;
  }
  return true;
}

void Hide(core::Person& person, std::initializer_list<KeypointId> ids) {
  for (KeypointId id : ids) person.at(id).score = 0.0f;
}

TEST(PositionConfigTest, ValidateRejectsBadValues) {
  EXPECT_TRUE(PositionConfig().Validate().ok());
  PositionConfig config;
  config.reference_distance_m = 0.0;
  EXPECT_FALSE(config.Validate().ok());
  config = PositionConfig();
  config.min_keypoint_score = 1.0f;
  EXPECT_FALSE(config.Validate().ok());
  config = PositionConfig();
  config.min_limb_length_px = -1.0;
  EXPECT_FALSE(config.Validate().ok());
}

TEST(PositionTest, OnAxisSkeletonGivesItsDistanceBack) {
  for (double d : {1.0, 1.3, 2.0, 2.7, 3.0, 4.0, 4.45, 5.0, 6.0, 6.1, 7.0, 7.9, 8.0, 9.5}) {
    const auto position = Estimate(Project(PepperCamera(), FacingCameraAt(d, 0.0)));
    ASSERT_TRUE(position.has_value()) << d;
    EXPECT_NEAR(position->distance, d, kDistanceTolerance * d) << d;
    EXPECT_NEAR(position->x, d, kDistanceTolerance * d) << d;
    EXPECT_NEAR(position->y, 0.0, 1e-3) << d;
    EXPECT_NEAR(position->bearing, 0.0, 1e-3) << d;
    EXPECT_FALSE(IsFaceLimb(position->reference_limb)) << d;
  }
}

TEST(PositionTest, OffAxisSkeletonGivesDistanceBearingAndLeftPositiveY) {
  for (double d : {2.0, 3.5, 5.0, 8.0}) {
    for (double bearing_deg : {-25.0, -12.5, -5.0, 5.0, 12.5, 25.0}) {
      const double bearing = DegToRad(bearing_deg);
      const core::Person person = Project(PepperCamera(), FacingCameraAt(d, bearing));
      const auto position = Estimate(person);
      ASSERT_TRUE(position.has_value()) << d << " m " << bearing_deg << " deg";
      EXPECT_NEAR(position->distance, d, kDistanceTolerance * d) << d << " m " << bearing_deg;
      EXPECT_NEAR(position->bearing, bearing, 0.005) << d << " m " << bearing_deg;
      // Robot's left (bearing > 0) is y > 0.
      EXPECT_EQ(position->y > 0.0, bearing > 0.0) << d << " m " << bearing_deg;
      EXPECT_NEAR(position->y, d * std::sin(bearing), kDistanceTolerance * d);
      EXPECT_NEAR(position->x, d * std::cos(bearing), kDistanceTolerance * d);
      // Facing the camera from bearing phi: theta = pi + phi, when the face
      // and both shoulders are in the image (psi = 0).
      if (AllFaceAndShouldersVisible(person)) {
        EXPECT_NEAR(NormalizeAngle(position->theta - (kPi + bearing)), 0.0, 0.01);
      }
    }
  }
}

TEST(PositionTest, ImageLeftIsTheRobotsLeft) {
  // A person whose neck is left of the image centre stands on the robot's left.
  const auto position =
      Estimate(Project(PepperCamera(), {/*x_m=*/3.0, /*y_m=*/1.0, /*theta_rad=*/kPi}));
  ASSERT_TRUE(position.has_value());
  const core::Person person = Project(PepperCamera(), {3.0, 1.0, kPi});
  EXPECT_LT(person.at(KeypointId::kNeck).x, 320.0f);
  EXPECT_NEAR(position->y, 1.0, 0.03);
  EXPECT_GT(position->bearing, 0.0);
}

// Turned 60 degrees: shoulders shrink to half, the legs and arms do not.
TEST(PositionTest, TurnedPersonUsesALimbThatIsNotForeshortened) {
  for (double d : {2.0, 4.0, 6.0}) {
    const auto position = Estimate(Project(PepperCamera(), FacingCameraAt(d, 0.0, DegToRad(60.0))));
    ASSERT_TRUE(position.has_value());
    EXPECT_NEAR(position->distance, d, kDistanceTolerance * d) << d;
    EXPECT_NE(position->reference_limb, Limb::kRightShoulder);
    EXPECT_NE(position->reference_limb, Limb::kLeftShoulder);
  }
}

// With the reference limb alone and the arms competing (the paper), the least
// foreshortened limb of a person turned 60 degrees is the arm nearer the
// camera, which hangs 0.22 m * sin(60 deg) = 0.19 m in front of the body's
// centre line: the distance is that arm's. pmf's default (arms after the trunk
// and legs, agreement band) gives the body's.
constexpr double kNearArmOffsetM = 0.19;

TEST(PositionTest, ReferenceLimbAloneGivesTheNearArmsDistance) {
  PositionConfig paper;
  paper.agreement_band = 0.0;
  paper.arms_with_body_limbs = true;
  for (double d : {2.0, 4.0, 6.0}) {
    const core::Person turned = Project(PepperCamera(), FacingCameraAt(d, 0.0, DegToRad(60.0)));
    const auto position =
        EstimatePosition(turned, DefaultProfile(PepperCamera()), PepperCamera(), paper);
    ASSERT_TRUE(position.has_value());
    EXPECT_NEAR(position->distance, d - kNearArmOffsetM, kDistanceTolerance * d) << d;
    const auto body =
        EstimatePosition(turned, DefaultProfile(PepperCamera()), PepperCamera(), PositionConfig{});
    ASSERT_TRUE(body.has_value());
    EXPECT_NEAR(body->distance, d, kDistanceTolerance * d) << d;
  }
}

// The original rule lets neck_to_nose compete: turned 60 degrees, the nose
// (11 cm in front of the neck) moves sideways, the limb looks longer than in
// the calibration pose, wins, and the distance reads short.
TEST(PositionTest, NeckToNoseCompetingWithBodyLimbsReadsTurnedPeopleShort) {
  PositionConfig original;
  original.neck_to_nose_with_body_limbs = true;
  original.agreement_band = 0.0;
  original.ground_contact = false;  // the limb rule alone, as the paper
  const core::Person person = Project(PepperCamera(), FacingCameraAt(4.0, 0.0, DegToRad(60.0)));
  const auto position =
      EstimatePosition(person, DefaultProfile(PepperCamera()), PepperCamera(), original);
  ASSERT_TRUE(position.has_value());
  EXPECT_EQ(position->reference_limb, Limb::kNeckToNose);
  EXPECT_LT(position->distance, (4.0 - kNearArmOffsetM) * 0.97);
  PositionConfig tiered = original;
  tiered.neck_to_nose_with_body_limbs = false;
  const auto body =
      EstimatePosition(person, DefaultProfile(PepperCamera()), PepperCamera(), tiered);
  ASSERT_TRUE(body.has_value());
  EXPECT_NE(body->reference_limb, Limb::kNeckToNose);
  EXPECT_NEAR(body->distance, 4.0 - kNearArmOffsetM, kDistanceTolerance * 4.0);
}

TEST(PositionTest, NeckToNoseIsUsedWhenNoOtherBodyLimbIs) {
  // Profile view: the shoulders overlap (neck-to-shoulder < 1 px), no arms or legs.
  core::Person person;
  person.at(KeypointId::kLeftShoulder) = {320.0f, 200.0f, 0.9f};
  person.at(KeypointId::kRightShoulder) = {320.5f, 200.0f, 0.9f};
  testing::DeriveNeck(person);
  person.at(KeypointId::kNose) = {330.0f, 170.0f, 0.9f};
  person.at(KeypointId::kRightEye) = {326.0f, 166.0f, 0.9f};
  const auto position = Estimate(person);
  ASSERT_TRUE(position.has_value());
  EXPECT_EQ(position->reference_limb, Limb::kNeckToNose);
}

TEST(PositionTest, CloseUpWithLegsOutOfTheImageStillGivesADistance) {
  // At 1 m Pepper's 44 deg vertical view spans 0.74-1.56 m above the floor.
  const core::Person person = Project(PepperCamera(), FacingCameraAt(1.0, 0.0));
  EXPECT_EQ(person.at(KeypointId::kLeftKnee).score, 0.0f);
  const auto position = Estimate(person);
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->distance, 1.0, kDistanceTolerance);
}

TEST(PositionTest, UpperBodyOnlyGivesADistance) {
  for (double d : {2.0, 5.0}) {
    core::Person person = Project(PepperCamera(), FacingCameraAt(d, DegToRad(10.0)));
    Hide(person, {KeypointId::kLeftHip, KeypointId::kRightHip, KeypointId::kLeftKnee,
                  KeypointId::kRightKnee, KeypointId::kLeftAnkle, KeypointId::kRightAnkle,
                  KeypointId::kLeftWrist, KeypointId::kRightWrist});
    const auto position = Estimate(person);
    ASSERT_TRUE(position.has_value());
    EXPECT_NEAR(position->distance, d, kDistanceTolerance * d) << d;
    EXPECT_NEAR(position->bearing, DegToRad(10.0), 0.005);
  }
}

// Only the face: nose, eyes and ears. The face lies 8-11 cm in front of the
// ear-shoulder line the distance refers to, so face limbs read up to ~4% short
// at 3 m: 5% tolerance.
TEST(PositionTest, FaceOnlyFallsBackToFaceLimbs) {
  for (double d : {1.5, 3.0, 4.0}) {
    core::Person person = Project(PepperCamera(), FacingCameraAt(d, DegToRad(-8.0)));
    for (std::size_t k = static_cast<std::size_t>(KeypointId::kLeftShoulder);
         k < core::kNumKeypoints; ++k) {
      person.keypoints[k].score = 0.0f;
    }
    const auto position = Estimate(person);
    ASSERT_TRUE(position.has_value()) << d;
    EXPECT_TRUE(IsFaceLimb(position->reference_limb)) << LimbName(position->reference_limb);
    EXPECT_NEAR(position->distance, d, 0.05 * d) << d;
    EXPECT_NEAR(position->bearing, DegToRad(-8.0), 0.01);  // from the keypoints' mean x
  }
}

TEST(PositionTest, NoUsableLimbGivesNothing) {
  core::Person empty;
  EXPECT_FALSE(Estimate(empty).has_value());

  core::Person one_point;
  one_point.at(KeypointId::kNose) = {320.0f, 200.0f, 0.9f};
  EXPECT_FALSE(Estimate(one_point).has_value());

  core::Person faint = Project(PepperCamera(), FacingCameraAt(3.0, 0.0));
  for (core::Keypoint& keypoint : faint.keypoints) keypoint.score = 0.05f;  // below 0.1
  EXPECT_FALSE(Estimate(faint).has_value());

  core::Person zero_length;  // both ends on the same pixel
  zero_length.at(KeypointId::kRightHip) = {300.0f, 300.0f, 0.9f};
  zero_length.at(KeypointId::kRightKnee) = {300.0f, 300.0f, 0.9f};
  EXPECT_FALSE(Estimate(zero_length).has_value());

  core::Person garbage = Project(PepperCamera(), FacingCameraAt(3.0, 0.0));
  garbage.at(KeypointId::kRightKnee).x = std::nanf("");
  garbage.at(KeypointId::kLeftKnee).x = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(Estimate(garbage).has_value());  // the NaN limbs are skipped, others remain
}

TEST(PositionTest, UncalibratedLimbsOrBadInputsGiveNothing) {
  const core::Person person = Project(PepperCamera(), FacingCameraAt(3.0, 0.0));
  EXPECT_FALSE(EstimatePosition(person, CalibrationProfile(), PepperCamera(), {}).has_value());
  EXPECT_FALSE(
      EstimatePosition(person, DefaultProfile(PepperCamera()), CameraModel{0, 0}, {}).has_value());
  PositionConfig bad;
  bad.reference_distance_m = -3.0;
  EXPECT_FALSE(
      EstimatePosition(person, DefaultProfile(PepperCamera()), PepperCamera(), bad).has_value());
}

TEST(PositionTest, ProfileOfAnotherCameraIsScaledToThisOne) {
  const CameraModel hd{1280, 960, DegToRad(57.2)};
  const core::Person person = Project(PepperCamera(), FacingCameraAt(4.2, 0.2));
  const auto position = EstimatePosition(person, DefaultProfile(hd), PepperCamera(), {});
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->distance, 4.2, kDistanceTolerance * 4.2);
}

TEST(PositionTest, ReferenceLimbWithoutAValueAtTheReferenceDistanceIsStillUsed) {
  // The original table lacks calves at 2 m; here nothing is measured at 3 m.
  CalibrationProfile profile = DefaultProfile(PepperCamera());
  for (Limb limb : AllLimbs()) profile.ClearLength(limb, 2);
  const auto position = EstimatePosition(Project(PepperCamera(), FacingCameraAt(3.0, 0.0)), profile,
                                         PepperCamera(), {});
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->distance, 3.0, kDistanceTolerance * 3.0);
}

TEST(PositionTest, LengthInterpolationIsAvailableAndWorseBetweenMetres) {
  PositionConfig linear;
  linear.interpolation = DistanceInterpolation::kLength;
  const core::Person person = Project(PepperCamera(), FacingCameraAt(1.5, 0.0));
  const auto by_length =
      EstimatePosition(person, DefaultProfile(PepperCamera()), PepperCamera(), linear);
  const auto by_inverse = Estimate(person);
  ASSERT_TRUE(by_length && by_inverse);
  EXPECT_GT(std::abs(by_length->distance - 1.5), 5.0 * std::abs(by_inverse->distance - 1.5));
}

// Orientation (paper 001 eq. 2) on hand-built keypoints. Image x grows to
// the right; a person facing the camera shows their right side on the image left.
core::Person HandBuilt(std::initializer_list<std::pair<KeypointId, core::Keypoint>> keypoints) {
  core::Person person;
  for (const auto& [id, keypoint] : keypoints) person.at(id) = keypoint;
  return person;
}

constexpr float kMin = kDefaultMinKeypointScore;

TEST(OrientationTest, FrontalFaceAndShouldersFaceTheRobot) {
  const core::Person person = HandBuilt({{KeypointId::kNose, {320, 100, 0.9f}},
                                         {KeypointId::kRightEye, {315, 95, 0.9f}},
                                         {KeypointId::kLeftEye, {325, 95, 0.9f}},
                                         {KeypointId::kRightEar, {308, 98, 0.8f}},
                                         {KeypointId::kLeftEar, {332, 98, 0.8f}},
                                         {KeypointId::kRightShoulder, {295, 140, 0.9f}},
                                         {KeypointId::kLeftShoulder, {345, 140, 0.9f}}});
  EXPECT_NEAR(SideBalance(person, kMin), 0.0, 1e-9);
  EXPECT_TRUE(FacesCamera(person, kMin));
  EXPECT_NEAR(OrientationRad(person, /*bearing_rad=*/0.0, kMin), kPi, 1e-9);
  // Seen at bearing 0.3 rad (robot's left), facing the camera = facing pi + 0.3.
  EXPECT_NEAR(OrientationRad(person, /*bearing_rad=*/0.3, kMin), -kPi + 0.3, 1e-9);
}

TEST(OrientationTest, FrontTurnedCounterClockwiseShowsMoreOfTheRightSide) {
  // The left ear is hidden behind the head: psi = (2.6 - 1.8) / 4.4 > 0.
  const core::Person person = HandBuilt({{KeypointId::kNose, {318, 100, 0.9f}},
                                         {KeypointId::kRightEye, {312, 95, 0.9f}},
                                         {KeypointId::kLeftEye, {320, 95, 0.9f}},
                                         {KeypointId::kRightEar, {300, 98, 0.8f}},
                                         {KeypointId::kRightShoulder, {298, 140, 0.9f}},
                                         {KeypointId::kLeftShoulder, {335, 140, 0.9f}}});
  const double psi = SideBalance(person, kMin);
  EXPECT_NEAR(psi, (2.6 - 1.8) / 4.4, 1e-6);
  EXPECT_TRUE(FacesCamera(person, kMin));
  // theta = pi/2 * psi + pi: just past pi, i.e. near -pi after normalising.
  EXPECT_NEAR(OrientationRad(person, 0.0, kMin), NormalizeAngle(kPi + kPi / 2.0 * psi), 1e-6);
  EXPECT_LT(OrientationRad(person, 0.0, kMin), -kPi / 2.0);
}

TEST(OrientationTest, RightProfileFacesTheRobotsRight) {
  // Only the right side is seen, nose included: psi = 1, theta = 3 pi / 2 = -pi/2.
  const core::Person person = HandBuilt({{KeypointId::kNose, {300, 100, 0.7f}},
                                         {KeypointId::kRightEye, {310, 95, 0.9f}},
                                         {KeypointId::kRightEar, {330, 98, 0.9f}},
                                         {KeypointId::kRightShoulder, {325, 140, 0.9f}}});
  EXPECT_NEAR(SideBalance(person, kMin), 1.0, 1e-9);
  EXPECT_TRUE(FacesCamera(person, kMin));
  EXPECT_NEAR(OrientationRad(person, 0.0, kMin), -kPi / 2.0, 1e-9);
  // The same profile without the nose counts as a back view; eq. 2 gives the
  // same angle there (0 - pi/2 * 1), so the two branches agree at profiles.
  core::Person no_nose = person;
  no_nose.at(KeypointId::kNose).score = 0.0f;
  EXPECT_FALSE(FacesCamera(no_nose, kMin));
  EXPECT_NEAR(OrientationRad(no_nose, 0.0, kMin), -kPi / 2.0, 1e-9);
}

TEST(OrientationTest, LeftProfileFacesTheRobotsLeft) {
  const core::Person person = HandBuilt({{KeypointId::kNose, {340, 100, 0.7f}},
                                         {KeypointId::kLeftEye, {330, 95, 0.9f}},
                                         {KeypointId::kLeftEar, {310, 98, 0.9f}},
                                         {KeypointId::kLeftShoulder, {315, 140, 0.9f}}});
  EXPECT_NEAR(SideBalance(person, kMin), -1.0, 1e-9);
  EXPECT_NEAR(OrientationRad(person, 0.0, kMin), kPi / 2.0, 1e-9);
}

TEST(OrientationTest, BackViewFacesAwayFromTheRobot) {
  // Seen from behind: the right shoulder is on the image right, no nose.
  const core::Person person = HandBuilt({{KeypointId::kRightEar, {332, 98, 0.6f}},
                                         {KeypointId::kLeftEar, {308, 98, 0.6f}},
                                         {KeypointId::kRightShoulder, {345, 140, 0.9f}},
                                         {KeypointId::kLeftShoulder, {295, 140, 0.9f}}});
  EXPECT_FALSE(FacesCamera(person, kMin));
  EXPECT_NEAR(OrientationRad(person, 0.0, kMin), 0.0, 1e-9);
  // Shoulder order wins over a hallucinated nose.
  core::Person with_nose = person;
  with_nose.at(KeypointId::kNose) = {320, 100, 0.3f};
  EXPECT_FALSE(FacesCamera(with_nose, kMin));
}

TEST(OrientationTest, BackTurnedCounterClockwiseShowsMoreOfTheLeftSide) {
  // Turned CCW from facing away, the left side comes toward the camera: psi < 0, theta > 0.
  const core::Person person = HandBuilt({{KeypointId::kLeftEar, {305, 98, 0.8f}},
                                         {KeypointId::kRightShoulder, {340, 140, 0.5f}},
                                         {KeypointId::kLeftShoulder, {300, 140, 0.9f}}});
  const double psi = SideBalance(person, kMin);
  EXPECT_LT(psi, 0.0);
  EXPECT_FALSE(FacesCamera(person, kMin));
  EXPECT_NEAR(OrientationRad(person, 0.0, kMin), -kPi / 2.0 * psi, 1e-9);
  EXPECT_GT(OrientationRad(person, 0.0, kMin), 0.0);
}

TEST(OrientationTest, OneShoulderFallsBackToTheNose) {
  const core::Person front = HandBuilt(
      {{KeypointId::kNose, {320, 100, 0.9f}}, {KeypointId::kRightShoulder, {300, 140, 0.9f}}});
  EXPECT_TRUE(FacesCamera(front, kMin));
  const core::Person nothing;
  EXPECT_FALSE(FacesCamera(nothing, kMin));
  EXPECT_EQ(SideBalance(nothing, kMin), 0.0);
}

TEST(OrientationTest, NormalizeAngleIsInMinusPiToPi) {
  EXPECT_NEAR(NormalizeAngle(kPi), kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(3.0 * kPi), kPi, 1e-9);
  EXPECT_NEAR(NormalizeAngle(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(0.25), 0.25, 1e-12);
}

TEST(OrientationTest, ProjectedSkeletonTurnedAwayReadsAsBack) {
  // theta = 0: back to the robot; the projection puts the right shoulder on the image right.
  core::Person person = Project(PepperCamera(), {/*x_m=*/3.0, /*y_m=*/0.0, 0.0});
  person.at(KeypointId::kNose).score = 0.0f;  // hidden by the head
  const auto position = Estimate(person);
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->theta, 0.0, 1e-6);
  EXPECT_NEAR(position->distance, 3.0, kDistanceTolerance * 3.0);
}

}  // namespace
}  // namespace pmf::geometry
