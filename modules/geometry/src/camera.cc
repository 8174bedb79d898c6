#include "pmf/geometry/camera.h"

#include <cmath>
#include <string>

namespace pmf::geometry {

double CameraModel::FocalLengthPx() const {
  return 0.5 * static_cast<double>(image_width) / std::tan(0.5 * horizontal_fov_rad);
}

double CameraModel::CentreXPx() const { return 0.5 * static_cast<double>(image_width); }

double CameraModel::CentreYPx() const { return 0.5 * static_cast<double>(image_height); }

double CameraModel::BearingRad(double x_px) const {
  return std::atan((CentreXPx() - x_px) / FocalLengthPx());
}

core::Status CameraModel::Validate() const {
  if (image_width <= 0 || image_height <= 0) {
    return absl::InvalidArgumentError("camera image size must be positive, got " +
                                      std::to_string(image_width) + "x" +
                                      std::to_string(image_height));
  }
  if (!std::isfinite(horizontal_fov_rad) || horizontal_fov_rad <= 0.0 ||
      horizontal_fov_rad >= std::numbers::pi) {
    return absl::InvalidArgumentError(
        "camera horizontal field of view must be in (0, 180) deg, got " +
        std::to_string(RadToDeg(horizontal_fov_rad)) + " deg");
  }
  if (!std::isfinite(pitch_rad) || std::abs(pitch_rad) >= 0.5 * std::numbers::pi) {
    return absl::InvalidArgumentError("camera pitch must be in (-90, 90) deg, got " +
                                      std::to_string(RadToDeg(pitch_rad)) + " deg");
  }
  if (!std::isfinite(height_m) || height_m < 0.0) {
    return absl::InvalidArgumentError("camera height above the floor must be >= 0 m, got " +
                                      std::to_string(height_m) + " m");
  }
  return absl::OkStatus();
}

CameraModel LevelCamera(CameraModel camera) {
  camera.pitch_rad = 0.0;
  return camera;
}

core::Person Levelled(const core::Person& person, const CameraModel& camera) {
  if (camera.pitch_rad == 0.0) return person;
  const double f = camera.FocalLengthPx();
  const double cx = camera.CentreXPx();
  const double cy = camera.CentreYPx();
  const double c = std::cos(camera.pitch_rad);
  const double s = std::sin(camera.pitch_rad);
  core::Person level = person;
  for (core::Keypoint& keypoint : level.keypoints) {
    const double right = (keypoint.x - cx) / f;
    const double down = (keypoint.y - cy) / f;
    // The camera's axis is (0, sin p, cos p) and its "down" (0, cos p, -sin p)
    // in the level camera's frame (y down): a camera pitched down sees the
    // level camera's lower rays at its centre.
    const double level_down = down * c + s;
    const double level_forward = c - down * s;
    if (!(level_forward > 0.0)) {
      keypoint.score = 0.0f;
      continue;
    }
    keypoint.x = static_cast<float>(cx + f * right / level_forward);
    keypoint.y = static_cast<float>(cy + f * level_down / level_forward);
  }
  return level;
}

}  // namespace pmf::geometry
