// The default calibration profile: an anthropometric average adult pushed
// through the pinhole camera model, so any camera whose horizontal field of
// view is known gets a profile without calibrating (reference.md 3.2).
// docs/calibration.md compares it with the original measured table.
//
// The profile is what calibrating with that adult would measure: the adult
// stands on the optical axis facing the camera at 1..8 m and every limb is
// measured in the projected image. Body limbs lie in the body's frontal plane,
// so they come out exactly f * L / d. The nose and eyes are 3-11 cm in front
// of that plane and, for Pepper, ~0.4 m above the camera, so the neck-to-nose
// and face limbs come out longer than f * L / d (+8% for neck-to-nose at 3 m):
// leaving that out would make them the "least foreshortened" limb on every
// real face and bias the distance short by as much.
#pragma once

#include <array>

#include "pmf/core/person.h"
#include "pmf/geometry/calibration_profile.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

// A point of the body in the person's own frame.
struct BodyPoint {
  double left = 0.0;     // [m] towards the person's own left, from the body's midline
  double up = 0.0;       // [m] above the ground
  double forward = 0.0;  // [m] the way the person faces, from the ear-shoulder plumb line
};

// [m] Stature of the average adult: 1.70 m, the rounded mid-point of adult men
// (~1.76 m) and women (~1.63 m) in Europe and North America (NCD Risk Factor
// Collaboration, "A century of trends in adult human height", eLife 2016).
inline constexpr double kAverageAdultStatureM = 1.70;
// The ankle joint centre above the floor as a share of stature (Drillis &
// Contini via Winter fig. 4.1: the foot's height below the ankle, 0.039 H).
inline constexpr double kAnkleHeightOfStature = 0.039;

// The average adult standing straight, arms hanging, feet under the hips, as
// MoveNet labels a body (COCO-17 points plus the derived mid-shoulder neck),
// indexed by core::KeypointId. Proportions of stature from Drillis & Contini
// (1966) as tabulated by Winter, "Biomechanics and Motor Control of Human
// Movement", fig. 4.1; head details in default_profile.cc.
const std::array<BodyPoint, core::kNumKeypoints>& AverageAdultKeypoints();

// [m] Length of `limb` of the average adult seen from the front (the forward
// offsets dropped): what a distant camera facing the person measures.
double AverageAdultLimbLengthM(Limb limb);

// Where a person stands, in the map frame of position.h (origin on the floor
// below the camera, x forward, y left, theta CCW, pi = facing the robot).
struct BodyPlacement {
  double x_m = 0.0;        // [m] forward, of the ear-shoulder plumb line
  double y_m = 0.0;        // [m] left
  double theta_rad = 0.0;  // [rad] the way the person faces
};

// The average adult at `placement` through `camera` (height camera.height_m,
// pitched by camera.pitch_rad, image centre = principal point, y down): every
// COCO keypoint in front of
// the camera gets score 1 (including those outside the image: clipping is the
// caller's business), the rest score 0; the neck is the 2D mid-shoulder
// point, as the pose stage derives it. Box = extent of the scored keypoints.
core::Person ProjectAverageAdult(const CameraModel& camera, const BodyPlacement& placement);

// The same for any body given as points of the person's own frame (e.g. a
// taller adult: AverageAdultKeypoints scaled, or a seated one).
using Body = std::array<BodyPoint, core::kNumKeypoints>;
core::Person ProjectBody(const CameraModel& camera, const BodyPlacement& placement,
                         const Body& body);

// The average adult's proportions at another stature [m].
Body AdultOfStature(double stature_m);

// [m] The default profile's distances: 1..8 m, as the original table.
inline constexpr std::array<double, 8> kDefaultProfileDistancesM = {1, 2, 3, 4, 5, 6, 7, 8};

// Every limb at every default distance, measured on ProjectAverageAdult at
// (d, 0, pi) through the camera made level (a profile describes the level
// camera; the position stage levels a pitched camera's image before using
// it). An invalid camera gives an empty profile.
CalibrationProfile DefaultProfile(const CameraModel& camera);

}  // namespace pmf::geometry
