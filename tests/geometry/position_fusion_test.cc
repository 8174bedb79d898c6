// The synthetic distance set of docs/calibration.md ("Ground contact and
// fusion"): adults of varied stature rendered through Pepper's 640x480 head
// camera at 1-10 m, level and pitched, with keypoint noise and an error in the
// pitch the robot reports; the limb distance alone (the default profile, as
// before the fusion) against the fused one, per distance band. Prints the
// table; asserts the fused error bounds stated there. Fixed seed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/position.h"
#include "projected_skeleton.h"

namespace pmf::geometry {
namespace {

using testing::AddKeypointNoise;
using testing::FacingCameraAt;
using testing::PepperCamera;
using testing::Project;
using testing::Quantile;

constexpr unsigned kSeed = 20261220;
constexpr int kPeoplePerBand = 300;
// [m] Adult stature: mean 1.70 m, sd 0.095 m (both sexes together: the sd
// within a sex ~7 cm, the sexes 13 cm apart; NCD-RisC, eLife 2016), kept in
// 1.45-1.95 m.
constexpr double kStatureMeanM = 1.70;
constexpr double kStatureSdM = 0.095;
constexpr double kKeypointNoisePx = 2.0;  // [px] on every keypoint, x and y
constexpr double kPitchErrorSdDeg = 0.5;  // [deg] reported pitch minus true pitch
constexpr double kMaxBearingRad = 0.35;   // [rad] +-20 deg: inside the 57.2 deg view
constexpr double kMaxTurnRad = 0.5;       // [rad] +-29 deg from facing the camera

struct Band {
  double from_m;
  double to_m;
};
constexpr Band kBands[] = {{1, 2}, {2, 4}, {4, 6}, {6, 8}, {8, 10}};

struct BandErrors {
  std::vector<double> limbs;  // relative errors, signed
  std::vector<double> fused;
  std::vector<double> pitch_ignored;  // fused, the camera taken as level
  int ground_contact_used = 0;
  int people = 0;
};

std::vector<double> Absolute(std::vector<double> values) {
  for (double& v : values) v = std::abs(v);
  return values;
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

// One band of people through a camera pitched by `pitch_deg` (> 0 = down).
BandErrors RunBand(const Band& band, double pitch_deg, std::mt19937& random) {
  CameraModel truth = PepperCamera();
  truth.pitch_rad = DegToRad(pitch_deg);
  const CalibrationProfile profile = DefaultProfile(truth);
  std::uniform_real_distribution<double> distance(band.from_m, band.to_m);
  std::uniform_real_distribution<double> bearing(-kMaxBearingRad, kMaxBearingRad);
  std::uniform_real_distribution<double> turn(-kMaxTurnRad, kMaxTurnRad);
  std::normal_distribution<double> stature(kStatureMeanM, kStatureSdM);
  std::normal_distribution<double> pitch_error(0.0, kPitchErrorSdDeg);
  PositionConfig limbs_only;
  limbs_only.ground_contact = false;
  const PositionConfig fused_config;
  BandErrors errors;
  for (int i = 0; i < kPeoplePerBand; ++i) {
    const double d = distance(random);
    const double height = std::clamp(stature(random), 1.45, 1.95);
    core::Person person =
        Project(truth, FacingCameraAt(d, bearing(random), turn(random)), AdultOfStature(height));
    AddKeypointNoise(person, kKeypointNoisePx, random);
    CameraModel reported = truth;
    reported.pitch_rad = DegToRad(pitch_deg + pitch_error(random));
    const auto limb = EstimatePosition(person, profile, reported, limbs_only);
    const auto fused = EstimatePosition(person, profile, reported, fused_config);
    const auto ignored = EstimatePosition(person, profile, LevelCamera(truth), fused_config);
    if (!limb || !fused || !ignored) continue;
    errors.pitch_ignored.push_back(ignored->distance / d - 1.0);
    ++errors.people;
    errors.limbs.push_back(limb->distance / d - 1.0);
    errors.fused.push_back(fused->distance / d - 1.0);
    if (fused->distance_source == DistanceSource::kLimbsAndGroundContact) {
      ++errors.ground_contact_used;
    }
  }
  return errors;
}

struct Bound {
  double median;  // largest median |relative error| of the fused distance
  double p90;     // largest 90th percentile
};

void PrintAndCheck(double pitch_deg, const Bound (&bounds)[5]) {  // NOLINT: one per band
  std::mt19937 random(kSeed + static_cast<unsigned>(pitch_deg * 10 + 1000));
  std::printf(
      "camera pitch %+.0f deg (reported with %.1f deg sd), %d people per band, stature "
      "%.2f +- %.3f m, %.0f px noise, 640x480, HFOV 57.2 deg, 1.15 m high\n",
      pitch_deg, kPitchErrorSdDeg, kPeoplePerBand, kStatureMeanM, kStatureSdM, kKeypointNoisePx);
  std::printf(
      "band [m] |   limbs (default): bias median    p90 |   fused: bias median    p90 | "
      "ground contact used | pitch taken as 0, fused: bias median\n");
  for (std::size_t b = 0; b < std::size(kBands); ++b) {
    const Band& band = kBands[b];
    const BandErrors e = RunBand(band, pitch_deg, random);
    const double limb_median = Quantile(Absolute(e.limbs), 0.5);
    const double fused_median = Quantile(Absolute(e.fused), 0.5);
    const double fused_p90 = Quantile(Absolute(e.fused), 0.9);
    std::printf(
        "%4.0f-%-3.0f |           %+6.1f%% %5.1f%% %5.1f%% | %+6.1f%% %5.1f%% %5.1f%% | "
        "%10d of %d |                   %+6.1f%% %5.1f%%\n",
        band.from_m, band.to_m, 100 * Mean(e.limbs), 100 * limb_median,
        100 * Quantile(Absolute(e.limbs), 0.9), 100 * Mean(e.fused), 100 * fused_median,
        100 * fused_p90, e.ground_contact_used, e.people, 100 * Mean(e.pitch_ignored),
        100 * Quantile(Absolute(e.pitch_ignored), 0.5));
    EXPECT_GE(e.people, kPeoplePerBand * 95 / 100) << band.from_m << "-" << band.to_m << " m";
    EXPECT_LE(fused_median, bounds[b].median) << band.from_m << "-" << band.to_m << " m";
    EXPECT_LE(fused_p90, bounds[b].p90) << band.from_m << "-" << band.to_m << " m";
  }
}

// The bounds docs/calibration.md states: median and p90 of |error| per band.
// Bands 1-2, 2-4, 4-6, 6-8, 8-10 m. Where the feet are in view (from 2.7 m
// level, 1.7 m pitched 10 deg down, 4.3 m pitched 8 deg up) the fused median
// is within 4 % to 6 m, 5 % to 8 m, 7 % to 10 m.
constexpr Bound kFeetInViewBounds[5] = {
    {0.06, 0.14}, {0.04, 0.08}, {0.04, 0.08}, {0.05, 0.11}, {0.07, 0.15}};

TEST(PositionFusionTest, LevelCameraSyntheticSet) {
  PrintAndCheck(/*pitch_deg=*/0.0, kFeetInViewBounds);
}

TEST(PositionFusionTest, PitchedDownCameraSyntheticSet) {
  PrintAndCheck(/*pitch_deg=*/10.0, kFeetInViewBounds);
}

// Pitched up, the feet leave the view below 4.3 m: limbs alone at 2-4 m.
TEST(PositionFusionTest, PitchedUpCameraSyntheticSet) {
  PrintAndCheck(/*pitch_deg=*/-8.0,
                {{0.06, 0.14}, {0.06, 0.12}, {0.04, 0.09}, {0.05, 0.11}, {0.07, 0.15}});
}

// Ignoring a 10-degree pitch ruins the ground contact; levelling fixes both.
TEST(PositionFusionTest, PitchedCameraIsHandled) {
  CameraModel truth = PepperCamera();
  truth.pitch_rad = DegToRad(10.0);
  const CalibrationProfile profile = DefaultProfile(truth);
  const core::Person person = Project(truth, FacingCameraAt(6.0, 0.2));
  const auto position = EstimatePosition(person, profile, truth, PositionConfig{});
  ASSERT_TRUE(position.has_value());
  EXPECT_EQ(position->distance_source, DistanceSource::kLimbsAndGroundContact);
  EXPECT_NEAR(position->distance, 6.0, 0.03);                  // [m]
  EXPECT_NEAR(position->bearing, 0.2, 0.002);                  // [rad]
  EXPECT_NEAR(*position->ground_contact_distance, 6.0, 0.03);  // [m]
  // Told the camera is level, the feet seem to stand near the horizon: the
  // ground contact reads hundreds of metres, with an sd that grows with its
  // square, so it carries almost no weight and the limbs decide; the limbs of
  // a person below the axis of a camera pitched down come out a little
  // longer, so the distance reads short.
  CameraModel level = truth;
  level.pitch_rad = 0.0;
  const auto unlevelled = EstimatePosition(person, profile, level, PositionConfig{});
  ASSERT_TRUE(unlevelled.has_value());
  EXPECT_GT(*unlevelled->ground_contact_distance, 100.0);  // [m]
  EXPECT_NEAR(unlevelled->distance, unlevelled->limb_distance, 0.01 * unlevelled->limb_distance);
  std::printf("6 m, camera pitched 10 deg down: levelled %.3f m, pitch ignored %.3f m (limbs)\n",
              position->distance, unlevelled->limb_distance);
  EXPECT_LT(unlevelled->limb_distance, 5.95);  // [m] -1.2 %
}

// A tall person reads near by the limbs; the ground contact pulls it back.
TEST(PositionFusionTest, TallPersonIsPlacedByTheFeet) {
  const CameraModel camera = PepperCamera();
  const CalibrationProfile profile = DefaultProfile(camera);
  const core::Person tall = Project(camera, FacingCameraAt(5.0, 0.0), AdultOfStature(1.90));
  PositionConfig limbs_only;
  limbs_only.ground_contact = false;
  const auto limb = EstimatePosition(tall, profile, camera, limbs_only);
  const auto fused = EstimatePosition(tall, profile, camera, PositionConfig{});
  ASSERT_TRUE(limb && fused);
  EXPECT_NEAR(limb->distance, 5.0 * 1.70 / 1.90, 0.05);  // [m] 4.47: 10.5 % near
  EXPECT_EQ(fused->distance_source, DistanceSource::kLimbsAndGroundContact);
  // sd 0.43 m (ground contact) and 0.31 m (7 % of 4.47 m) weigh 0.35 : 0.65,
  // and the feet give 5.0 m: 4.66 m.
  EXPECT_NEAR(fused->distance, 4.66, 0.05);  // [m]
  EXPECT_LT(fused->distance_sd, limb->distance_sd);
}

// Feet that are not on the floor (a chair's rung, a step) disagree with the
// limbs beyond the gate: the limb distance stays.
TEST(PositionFusionTest, FeetOffTheFloorAreNotUsed) {
  const CameraModel camera = PepperCamera();
  const CalibrationProfile profile = DefaultProfile(camera);
  core::Person person = Project(camera, FacingCameraAt(4.0, 0.0));
  // Feet 0.5 m above the floor at 4 m: 0.5 * 586.9 / 4 = 73 px higher.
  person.at(core::KeypointId::kLeftAnkle).y -= 73.0f;
  person.at(core::KeypointId::kRightAnkle).y -= 73.0f;
  const auto position = EstimatePosition(person, profile, camera, PositionConfig{});
  ASSERT_TRUE(position.has_value());
  EXPECT_EQ(position->distance_source, DistanceSource::kLimbs);
  EXPECT_NEAR(position->distance, position->limb_distance, 1e-12);
}

}  // namespace
}  // namespace pmf::geometry
