// The camera's height and pitch from photos of a person standing at known
// distances with the feet in view (the calibration photos of `pmf calibrate`):
// the values that make the ground contact distance (ground_contact.h) of
// every photo equal its given distance. A robot's head pitch, its lean, a
// floor's slope and the lens's principal point all shift the horizon row; the
// fitted pitch takes them all in (docs/calibration.md, "The camera model").
//
// For a pitch p the ground contact of photo i is (h - Y_a) g_i(p), so in logs
// log D_i = log(h - Y_a) + log g_i(p): for each p the best height is the mean
// of log D_i - log g_i(p); p is searched on a 0.01 deg grid in [-30, 30] deg
// for the smallest sum of squared log errors. The height is fitted only when
// at least kMinPhotosForHeight photos span a distance ratio of
// kMinDistanceRatioForHeight (else height and pitch trade off: nearly the same
// row shift); otherwise the camera's given height is kept and only the pitch
// is fitted.
#pragma once

#include <optional>
#include <span>

#include "pmf/core/person.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/ground_contact.h"

namespace pmf::geometry {

inline constexpr int kMinPhotosForHeight = 3;
inline constexpr double kMinDistanceRatioForHeight = 1.8;

struct FloorPhoto {
  double distance_m = 0.0;  // [m] given: along the floor from below the camera
  core::Person person;      // the person's keypoints in that photo
};

struct FloorFit {
  double height_m = 0.0;       // [m] the optical centre above the floor
  double pitch_rad = 0.0;      // [rad] > 0 = looking down (camera.h)
  bool height_fitted = false;  // false: camera.height_m kept
  int photos = 0;              // photos with an ankle in view
  double rms_log_error = 0.0;  // ~ relative error of the ground contact at the fit
};

// `camera` gives the image size, the field of view and (when not fitted) the
// height; its pitch is ignored. nullopt when no photo shows an ankle
// (GroundContactParams' rules) or the camera is invalid.
std::optional<FloorFit> FitFloor(std::span<const FloorPhoto> photos, const CameraModel& camera,
                                 const GroundContactParams& params);

}  // namespace pmf::geometry
