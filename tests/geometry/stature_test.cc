// Stature from one level camera (stature.h) on projected skeletons: the
// average adult's proportions at 1.50, 1.70 and 1.90 m, standing or seated,
// 1-6 m from Pepper's head camera (640x480, 57.2 deg, 1.15 m up), keypoints
// outside the image unseen. Prints each estimate and its method.
#include "pmf/geometry/stature.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "pmf/geometry/default_profile.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;

constexpr double kTolerance = 0.05;  // issue 10: within 5 %

// The seated adult: thighs level at knee height pointing at the camera,
// shanks upright, feet flat, the upper body lowered with the hips.
Body SeatedAdult(double stature_m) {
  Body body = AdultOfStature(stature_m);
  const auto at = [&body](KeypointId id) -> BodyPoint& {
    return body[static_cast<std::size_t>(id)];
  };
  const double knee_up = at(KeypointId::kLeftKnee).up;
  const double thigh = at(KeypointId::kLeftHip).up - knee_up;
  for (std::size_t k = 0; k < body.size(); ++k) {
    const auto id = static_cast<KeypointId>(k);
    if (id == KeypointId::kLeftKnee || id == KeypointId::kRightKnee ||
        id == KeypointId::kLeftAnkle || id == KeypointId::kRightAnkle) {
      body[k].forward += thigh;  // knees and feet a thigh's length ahead
    } else {
      body[k].up -= thigh;  // hips at knee height, and all above with them
    }
  }
  return body;
}

std::optional<StatureEstimate> Estimate(const core::Person& person, Posture posture) {
  const CameraModel camera = PepperCamera();
  const auto position = EstimatePosition(person, DefaultProfile(camera), camera, PositionConfig{});
  return EstimateStature(person, camera, posture, position, StatureConfig{});
}

const char* Name(StatureMethod method) {
  return method == StatureMethod::kGroundContact ? "ground contact" : "head at distance";
}

TEST(StatureTest, StandingAdultsWithin5PercentFrom1To6Metres) {
  for (const double stature : {1.50, 1.70, 1.90}) {
    for (double distance = 1.0; distance <= 6.0; distance += 0.5) {
      const core::Person person =
          Project(PepperCamera(), FacingCameraAt(distance, 0.0), AdultOfStature(stature));
      const auto estimate = Estimate(person, Posture::kStanding);
      ASSERT_TRUE(estimate.has_value()) << stature << " m tall at " << distance << " m";
      std::printf("standing %.2f m at %.1f m: %.3f m (%+.1f %%, %s)\n", stature, distance,
                  estimate->stature_m, 100.0 * (estimate->stature_m / stature - 1.0),
                  Name(estimate->method));
      EXPECT_NEAR(estimate->stature_m, stature, kTolerance * stature)
          << "at " << distance << " m, " << Name(estimate->method);
    }
  }
}

TEST(StatureTest, FeetInViewUseTheGroundAndNotTheLimbLengths) {
  // At 4 m Pepper's head camera sees the feet: the estimate does not lean
  // towards the average adult whose limbs the position stage assumes.
  const core::Person tall = Project(PepperCamera(), FacingCameraAt(4.0, 0.0), AdultOfStature(1.95));
  const auto estimate = Estimate(tall, Posture::kStanding);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_EQ(estimate->method, StatureMethod::kGroundContact);
  EXPECT_NEAR(estimate->stature_m, 1.95, 0.02);
}

// From 3.5 m: nearer, the feet (a thigh's length closer) are below the image.
TEST(StatureTest, SeatedAdultsWithTheirFeetInViewGetTheirStandingHeight) {
  for (const double stature : {1.50, 1.70, 1.90}) {
    for (double distance = 3.5; distance <= 6.0; distance += 0.5) {
      const core::Person person =
          Project(PepperCamera(), FacingCameraAt(distance, 0.0), SeatedAdult(stature));
      const auto estimate = Estimate(person, Posture::kSitting);
      ASSERT_TRUE(estimate.has_value()) << stature << " m tall at " << distance << " m";
      std::printf("seated %.2f m at %.1f m: %.3f m (%+.1f %%)\n", stature, distance,
                  estimate->stature_m, 100.0 * (estimate->stature_m / stature - 1.0));
      EXPECT_EQ(estimate->method, StatureMethod::kGroundContact);
      EXPECT_NEAR(estimate->stature_m, stature, kTolerance * stature) << "at " << distance << " m";
    }
  }
}

TEST(StatureTest, ASeatedPersonWithoutFeetInViewHasNoHeight) {
  // 1.5 m away the feet are below the image: the knees alone say nothing.
  const core::Person person = Project(PepperCamera(), FacingCameraAt(1.5, 0.0), SeatedAdult(1.7));
  EXPECT_FALSE(Estimate(person, Posture::kSitting).has_value());
}

TEST(StatureTest, LyingAndUndefinedPeopleHaveNoHeight) {
  const core::Person person = Project(PepperCamera(), FacingCameraAt(3.0, 0.0));
  EXPECT_FALSE(Estimate(person, Posture::kLying).has_value());
  EXPECT_FALSE(Estimate(person, Posture::kUndefined).has_value());
}

TEST(StatureTest, KeypointNoiseOfTwoPixelsStaysWithin5PercentTo4Metres) {
  std::mt19937 random(7);
  for (double distance = 1.0; distance <= 4.0; distance += 1.0) {
    double worst = 0.0;
    for (int trial = 0; trial < 50; ++trial) {
      core::Person person = Project(PepperCamera(), FacingCameraAt(distance, 0.0));
      testing::AddKeypointNoise(person, 2.0, random);
      const auto estimate = Estimate(person, Posture::kStanding);
      ASSERT_TRUE(estimate.has_value());
      worst = std::max(worst, std::abs(estimate->stature_m / kAverageAdultStatureM - 1.0));
    }
    std::printf("2 px noise at %.0f m: worst of 50 %.1f %%\n", distance, 100.0 * worst);
    EXPECT_LT(worst, kTolerance) << "at " << distance << " m";
  }
}

}  // namespace
}  // namespace pmf::geometry
