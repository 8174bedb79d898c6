#include "pmf/geometry/floor_fit.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/geometry/default_profile.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using testing::AddKeypointNoise;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;

// A camera 1.30 m high pitched 3 deg down photographs a 1.80 m person at
// `distances`; the fit is told the Pepper defaults (1.15 m, level).
std::vector<FloorPhoto> Photos(const std::vector<double>& distances, double noise_px = 0.0) {
  CameraModel truth = PepperCamera();
  truth.height_m = 1.30;
  truth.pitch_rad = DegToRad(3.0);
  std::mt19937 random(7);
  std::vector<FloorPhoto> photos;
  for (double d : distances) {
    core::Person person = Project(truth, FacingCameraAt(d, 0.0), AdultOfStature(1.80));
    if (noise_px > 0.0) AddKeypointNoise(person, noise_px, random);
    photos.push_back({d, person});
  }
  return photos;
}

TEST(FitFloorTest, RecoversHeightAndPitchFromThreeOrMoreDistances) {
  const auto fit = FitFloor(Photos({3.0, 4.0, 5.0, 6.0, 7.0}), PepperCamera(), {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(fit->height_fitted);
  EXPECT_EQ(fit->photos, 5);
  // The 1.80 m person's ankle is 0.4 cm above the average adult's: 0.3 % of
  // the 1.23 m above it, so the height comes out 0.4 cm high.
  EXPECT_NEAR(fit->height_m, 1.30, 0.01);            // [m]
  EXPECT_NEAR(RadToDeg(fit->pitch_rad), 3.0, 0.02);  // [deg] the grid is 0.01
  EXPECT_LT(fit->rms_log_error, 0.001);
}

TEST(FitFloorTest, NoisyKeypointsStillGiveHeightAndPitch) {
  const auto fit = FitFloor(Photos({2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5}, /*noise_px=*/2.0),
                            PepperCamera(), {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(fit->height_m, 1.30, 0.05);           // [m]
  EXPECT_NEAR(RadToDeg(fit->pitch_rad), 3.0, 0.5);  // [deg]
}

TEST(FitFloorTest, FewOrCloseDistancesFitThePitchAtTheGivenHeight) {
  CameraModel told = PepperCamera();
  told.height_m = 1.30;
  const auto fit = FitFloor(Photos({4.0, 5.0}), told, {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_FALSE(fit->height_fitted);
  EXPECT_DOUBLE_EQ(fit->height_m, 1.30);
  // [deg] The 0.4 cm higher ankle of a 1.80 m person, absorbed by the pitch
  // at a fixed height: 3.05 deg.
  EXPECT_NEAR(RadToDeg(fit->pitch_rad), 3.0, 0.1);
}

TEST(FitFloorTest, NoAnkleInViewGivesNothing) {
  std::vector<FloorPhoto> photos = Photos({4.0});
  photos[0].person.at(core::KeypointId::kLeftAnkle).score = 0.1f;
  photos[0].person.at(core::KeypointId::kRightAnkle).score = 0.1f;
  EXPECT_FALSE(FitFloor(photos, PepperCamera(), {}));
  EXPECT_FALSE(FitFloor({}, PepperCamera(), {}));
}

}  // namespace
}  // namespace pmf::geometry
