// Test skeletons: the default profile's average adult (default_profile.h)
// placed on the map and projected through the pinhole camera, with the
// detector's view: keypoints outside the image unseen, a score, noise.
#pragma once

#include <random>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/default_profile.h"

namespace pmf::geometry::testing {

// A person at `distance_m` along the ground and `bearing_rad` (CCW, > 0 =
// left), facing the camera, then turned by `turn_rad` (CCW seen from above).
BodyPlacement FacingCameraAt(double distance_m, double bearing_rad, double turn_rad = 0.0);

struct ProjectionOptions {
  // Keypoints outside the image get score 0, as a detector cannot see them.
  bool clip_to_image = true;
  float score = 0.9f;  // [0, 1] of every visible keypoint
};

// Pepper's head camera at 640x480 (reference.md 1, 3.2), 1.15 m above the floor.
CameraModel PepperCamera();

core::Person Project(const CameraModel& camera, const BodyPlacement& placement,
                     const ProjectionOptions& options = {});
// The same for another body (default_profile.h: AdultOfStature, or posed).
core::Person Project(const CameraModel& camera, const BodyPlacement& placement, const Body& body,
                     const ProjectionOptions& options = {});

// Recomputes the neck from the shoulders, as the pose stage does.
void DeriveNeck(core::Person& person);

// Adds N(0, sigma_px) to x and y of every visible COCO keypoint, then derives the neck.
void AddKeypointNoise(core::Person& person, double sigma_px, std::mt19937& random);

// The q-quantile of `values` (q in [0, 1]), linear between the two nearest
// ranks; 0 for no values. For the error statistics of the synthetic sets.
double Quantile(std::vector<double> values, double q);

}  // namespace pmf::geometry::testing
