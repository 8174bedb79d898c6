// The camera model the position stage assumes (reference.md 3.2, paper 001
// section 3.1): a pinhole whose principal point is the image centre, at a
// known height above a flat floor, its optical axis level (Pepper's head
// camera looking straight ahead, the paper's set-up) or pitched up or down by
// a known angle (a head that looks at people). Sources and the check of these
// defaults against SoftBank's camera pages: docs/calibration.md, "The camera
// model".
#pragma once

#include <numbers>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::geometry {

// Pepper's head (front) camera: 57.2 degrees horizontal field of view
// (reference.md 3.2, paper 001 eq. 1; SoftBank's NAOqi 2.0 camera page for the
// OV5640 top camera, at every 4:3 resolution: 640x480 and 1280x960 are the
// same view binned differently). NAOqi 2.4-2.8's pages give 56.3 degrees for
// the same sensor: a 1.9 % longer focal length, so distances at most 1.9 %
// longer; kept at the paper's value (docs/calibration.md).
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
  // [m] Optical centre above the floor. The ground contact distance and the
  // body height rest on it (ground_contact.h, stature.h); the default profile
  // uses it because the nose and face lie in front of the body's plane, so
  // their image lengths depend on how far above or below the camera they are
  // (default_profile.h).
  double height_m = kPepperCameraHeightM;
  // [rad] Optical axis below the horizontal: > 0 = looking down (the sign of
  // NAOqi's HeadPitch: a rotation about the y axis, left, turns x, forward,
  // toward -z, down), 0 = level. In (-pi/2, pi/2). The image is turned back to
  // a level camera at the same optical centre before anything is measured
  // (Levelled), so every stage keeps the level camera's geometry.
  double pitch_rad = 0.0;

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
  // mounting height, pitch in (-pi/2, pi/2).
  core::Status Validate() const;
};

// The same camera with its optical axis level (pitch 0).
CameraModel LevelCamera(CameraModel camera);

// The keypoints as a level camera at the same optical centre, with the same
// focal length and principal point, would see them: every pixel's ray
// ((u - cx)/f, (v - cy)/f, 1) (x right, y down, z along the axis) is rotated
// by the pitch about the camera's x axis and re-projected. A keypoint whose
// ray does not point in front of the level camera loses its score (0). With
// pitch 0 the person comes back unchanged. The box is left as it is.
core::Person Levelled(const core::Person& person, const CameraModel& camera);

}  // namespace pmf::geometry
