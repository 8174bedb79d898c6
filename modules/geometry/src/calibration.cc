#include "pmf/geometry/calibration.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace pmf::geometry {
namespace {

// Sample distances closer than this are the same calibrated distance: a
// tape measure reads to the millimetre.
constexpr double kSameDistanceM = 1e-3;  // [m]

// Distinct sample distances, increasing.
std::vector<double> DistinctDistances(const std::vector<CalibrationSample>& samples) {
  std::vector<double> distances;
  for (const CalibrationSample& sample : samples) distances.push_back(sample.distance_m);
  std::sort(distances.begin(), distances.end());
  std::vector<double> distinct;
  for (double d : distances) {
    if (distinct.empty() || d - distinct.back() >= kSameDistanceM) distinct.push_back(d);
  }
  return distinct;
}

std::size_t DistanceIndex(const std::vector<double>& distances, double d) {
  const auto it = std::min_element(distances.begin(), distances.end(), [d](double a, double b) {
    return std::abs(a - d) < std::abs(b - d);
  });
  return static_cast<std::size_t>(it - distances.begin());
}

}  // namespace

core::StatusOr<CalibrationProfile> BuildProfile(const std::vector<CalibrationSample>& samples,
                                                int image_width, double horizontal_fov_rad,
                                                float min_keypoint_score) {
  if (samples.empty()) return absl::InvalidArgumentError("calibration needs at least one sample");
  for (const CalibrationSample& sample : samples) {
    if (!std::isfinite(sample.distance_m) || sample.distance_m <= 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("calibration distance ", sample.distance_m,
                                                     " m is not a positive number of metres"));
    }
  }
  const std::vector<double> distances = DistinctDistances(samples);
  PMF_ASSIGN_OR_RETURN(CalibrationProfile profile,
                       CalibrationProfile::Create(image_width, horizontal_fov_rad, distances));

  // Per distance and limb: sum and count of the lengths seen.
  std::vector<std::array<double, kNumLimbs>> sums(distances.size());
  std::vector<std::array<int, kNumLimbs>> counts(distances.size());
  for (auto& row : sums) row.fill(0.0);
  for (auto& row : counts) row.fill(0);
  for (const CalibrationSample& sample : samples) {
    const std::size_t d = DistanceIndex(distances, sample.distance_m);
    for (Limb limb : AllLimbs()) {
      const std::optional<float> length = LimbLength(sample.person, limb, min_keypoint_score);
      if (!length || !std::isfinite(*length) || *length <= 0.0f) continue;
      sums[d][static_cast<std::size_t>(limb)] += *length;
      ++counts[d][static_cast<std::size_t>(limb)];
    }
  }
  for (std::size_t d = 0; d < distances.size(); ++d) {
    for (Limb limb : AllLimbs()) {
      const auto l = static_cast<std::size_t>(limb);
      if (counts[d][l] > 0)
        PMF_RETURN_IF_ERROR(profile.SetLength(limb, d, sums[d][l] / counts[d][l]));
    }
  }
  if (profile.empty()) {
    return absl::InvalidArgumentError(
        "no limb was visible in any calibration sample (both keypoints of a limb must score "
        "above " +
        std::to_string(min_keypoint_score) + ")");
  }
  return profile;
}

std::vector<LimbGrowth> LimbsNotShrinkingWithDistance(const CalibrationProfile& profile) {
  std::vector<LimbGrowth> growths;
  const std::vector<double>& distances = profile.distances_m();
  for (Limb limb : AllLimbs()) {
    std::optional<std::size_t> previous;  // the last distance index the limb is measured at
    for (std::size_t d = 0; d < distances.size(); ++d) {
      const std::optional<double> length = profile.length_px(limb, d);
      if (!length) continue;
      if (previous) {
        const double near_px = *profile.length_px(limb, *previous);
        if (*length >= near_px) {
          growths.push_back({limb, distances[*previous], near_px, distances[d], *length});
        }
      }
      previous = d;
    }
  }
  return growths;
}

std::optional<std::size_t> LargestPersonIndex(std::span<const core::Person> people) {
  std::optional<std::size_t> best;
  double best_area = -1.0;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const double area = static_cast<double>(people[i].bbox.width) * people[i].bbox.height;
    if (area > best_area) {
      best = i;
      best_area = area;
    }
  }
  return best;
}

}  // namespace pmf::geometry
