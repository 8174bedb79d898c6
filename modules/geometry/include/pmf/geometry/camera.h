// The camera model the position stage assumes (reference.md 3.2, paper 001
// section 3.1): a pinhole whose principal point is the image centre, mounted
// parallel to the ground (Pepper's head camera looking straight ahead).
#pragma once

#include <numbers>

#include "pmf/core/status.h"

namespace pmf::geometry {

// Pepper's head (front) camera: 57.2 degrees horizontal field of view
// (reference.md 3.2, paper 001 eq. 1).
inline constexpr double kPepperHorizontalFovDeg = 57.2;
// [m] Pepper's forehead camera above the floor: about 1.15 m on the 1.21 m
// robot (SoftBank's spec height), head level.
inline constexpr double kPepperCameraHeightM = 1.15;

inline constexpr double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }
inline constexpr double RadToDeg(double radians) { return radians * 180.0 / std::numbers::pi; }

struct CameraModel {
  int image_width = 0;   // [px]
  int image_height = 0;  // [px]
  // [rad] in (0, pi): a pinhole sees strictly less than 180 degrees.
  double horizontal_fov_rad = DegToRad(kPepperHorizontalFovDeg);
  // [m] Optical centre above the floor. Only the default profile uses it: the
  // nose and face lie in front of the body's plane, so their image lengths
  // depend on how far above or below the camera they are (default_profile.h).
  double height_m = kPepperCameraHeightM;

  // [px] f = (w/2) / tan(hfov/2): the image half-width seen at the half-angle.
  double FocalLengthPx() const;
  // [px] principal point = image centre (w/2, h/2): keypoints are continuous
  // pixel coordinates, so the image spans [0, w] x [0, h].
  double CentreXPx() const;
  double CentreYPx() const;
  // [rad] direction of image column `x_px`, counter-clockwise from the optical
  // axis seen from above: > 0 = image left = the robot's left.
  // atan((cx - x) / f).
  double BearingRad(double x_px) const;

  // Positive image size, field of view in (0, pi), finite non-negative
  // mounting height.
  core::Status Validate() const;
};

}  // namespace pmf::geometry
