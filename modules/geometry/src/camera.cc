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
  if (!std::isfinite(height_m) || height_m < 0.0) {
    return absl::InvalidArgumentError("camera height above the floor must be >= 0 m, got " +
                                      std::to_string(height_m) + " m");
  }
  return absl::OkStatus();
}

}  // namespace pmf::geometry
