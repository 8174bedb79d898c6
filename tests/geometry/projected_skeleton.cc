#include "projected_skeleton.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace pmf::geometry::testing {

using core::KeypointId;

BodyPlacement FacingCameraAt(double distance_m, double bearing_rad, double turn_rad) {
  return {distance_m * std::cos(bearing_rad), distance_m * std::sin(bearing_rad),
          std::numbers::pi + bearing_rad + turn_rad};
}

CameraModel PepperCamera() {
  return {/*image_width=*/640, /*image_height=*/480, DegToRad(kPepperHorizontalFovDeg),
          kPepperCameraHeightM};
}

void DeriveNeck(core::Person& person) {
  const core::Keypoint& left = person.at(KeypointId::kLeftShoulder);
  const core::Keypoint& right = person.at(KeypointId::kRightShoulder);
  person.at(KeypointId::kNeck) = {(left.x + right.x) * 0.5f, (left.y + right.y) * 0.5f,
                                  std::min(left.score, right.score)};
}

core::Person Project(const CameraModel& camera, const BodyPlacement& placement,
                     const ProjectionOptions& options) {
  return Project(camera, placement, AverageAdultKeypoints(), options);
}

core::Person Project(const CameraModel& camera, const BodyPlacement& placement, const Body& body,
                     const ProjectionOptions& options) {
  core::Person person = ProjectBody(camera, placement, body);
  person.score = options.score;
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    core::Keypoint& keypoint = person.keypoints[k];
    const bool inside = keypoint.x >= 0.0f && keypoint.x <= camera.image_width &&
                        keypoint.y >= 0.0f && keypoint.y <= camera.image_height;
    if (keypoint.score > 0.0f) {
      keypoint.score = (!options.clip_to_image || inside) ? options.score : 0.0f;
    }
  }
  DeriveNeck(person);
  return person;
}

void AddKeypointNoise(core::Person& person, double sigma_px, std::mt19937& random) {
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    core::Keypoint& keypoint = person.keypoints[k];
    if (keypoint.score <= 0.0f) continue;
    keypoint.x += static_cast<float>(noise(random));
    keypoint.y += static_cast<float>(noise(random));
  }
  DeriveNeck(person);
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double index = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(index));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (index - static_cast<double>(below)) * (values[above] - values[below]);
}

}  // namespace pmf::geometry::testing
