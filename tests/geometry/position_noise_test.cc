// How keypoint noise turns into distance error: skeletons of the default
// profile's own average adult at 1..8 m on Pepper's 640x480 camera, Gaussian
// noise on every keypoint, the relative error of the estimated distance.
// Prints a table; asserts only a loose bound. Fixed seed: same numbers every run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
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

constexpr int kTrials = 200;
constexpr unsigned kSeed = 20240501;

struct ErrorStats {
  double median = 0.0;
  double p90 = 0.0;
  int missing = 0;  // trials without an estimate
};

ErrorStats DistanceErrors(double distance_m, double sigma_px, const PositionConfig& config,
                          std::mt19937& random) {
  const CameraModel camera = PepperCamera();
  const CalibrationProfile profile = DefaultProfile(camera);
  const core::Person clean = Project(camera, FacingCameraAt(distance_m, 0.0));
  std::vector<double> errors;
  ErrorStats stats;
  for (int trial = 0; trial < kTrials; ++trial) {
    core::Person noisy = clean;
    AddKeypointNoise(noisy, sigma_px, random);
    const auto position = EstimatePosition(noisy, profile, camera, config);
    if (!position) {
      ++stats.missing;
      continue;
    }
    errors.push_back(std::abs(position->distance - distance_m) / distance_m);
  }
  if (!errors.empty()) {
    stats.median = Quantile(errors, 0.5);
    stats.p90 = Quantile(errors, 0.9);
  }
  return stats;
}

// Prints |estimated - true| / true per distance and noise level.
void PrintCurve(const PositionConfig& config, const char* title, bool check) {
  std::mt19937 random(kSeed);
  const double sigmas[] = {1.0, 2.0, 4.0};
  std::printf("%s: relative distance error, %d trials, 640 px, HFOV 57.2 deg\n", title, kTrials);
  std::printf("distance [m] |");
  for (double sigma : sigmas) std::printf("  sigma %.0f px: median   p90 |", sigma);
  std::printf("\n");
  for (int d = 1; d <= 8; ++d) {
    std::printf("%12d |", d);
    for (double sigma : sigmas) {
      const ErrorStats stats = DistanceErrors(d, sigma, config, random);
      std::printf("         %5.1f%% %5.1f%% |", 100.0 * stats.median, 100.0 * stats.p90);
      EXPECT_EQ(stats.missing, 0) << d << " m, sigma " << sigma;
      if (!check) continue;
      // Loose bounds; the measured curve is well inside them.
      if (sigma <= 2.0) {
        EXPECT_LT(stats.median, d <= 5 ? 0.05 : 0.10) << d << " m, sigma " << sigma;
        EXPECT_LT(stats.p90, 0.20) << d << " m, sigma " << sigma;
      } else if (d <= 4) {
        EXPECT_LT(stats.median, 0.10) << d << " m, sigma " << sigma;
      }
    }
    std::printf("\n");
  }
}

// The limb distance alone: the ground contact and its fusion have their own
// synthetic set (position_fusion_test.cc).
PositionConfig LimbsOnly() {
  PositionConfig config;
  config.ground_contact = false;
  return config;
}

TEST(PositionNoiseTest, DistanceErrorCurve) {
  PrintCurve(LimbsOnly(), "pmf default limb distance (agreement_band 0.15)", /*check=*/true);
}

// The paper's rule alone, printed for comparison: taking the largest noisy
// ratio biases the distance short (docs/calibration.md).
TEST(PositionNoiseTest, DistanceErrorCurveOfTheReferenceLimbAlone) {
  PositionConfig paper = LimbsOnly();
  paper.agreement_band = 0.0;
  PrintCurve(paper, "reference limb alone (agreement_band 0)", /*check=*/false);
}

}  // namespace
}  // namespace pmf::geometry
