// Building a calibration profile from people seen at known distances: the
// pure half of `pmf calibrate` (client/calibrate_command.h), which feeds it
// the largest person of each image the server analysed.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/calibration_profile.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

// One person standing straight and facing the camera at a known distance,
// on the optical axis (the calibration pose of paper 001 section 3.1).
struct CalibrationSample {
  double distance_m = 0.0;  // [m] from the camera, along the optical axis
  core::Person person;      // keypoints in pixels of an image `image_width` wide
};

// A profile with one distance per distinct sample distance (increasing), each
// limb's value the mean of its lengths over the samples at that distance in
// which both ends are visible (score > min_keypoint_score); a limb no sample
// at a distance shows is left unmeasured there. InvalidArgument for no
// samples, a distance that is not positive, a bad width or field of view, or
// when no sample shows any limb.
core::StatusOr<CalibrationProfile> BuildProfile(
    const std::vector<CalibrationSample>& samples, int image_width, double horizontal_fov_rad,
    float min_keypoint_score = kDefaultMinKeypointScore);

// A limb that is not shorter at a farther calibrated distance. A pinhole
// images a limb of length L at distance d f*L/d px long, so this is a
// measurement error: a misplaced or occluded keypoint, a limb cut by the image
// edge, or distances given in the wrong order.
struct LimbGrowth {
  Limb limb = Limb::kRightFlank;
  double near_m = 0.0;   // [m] the nearer of two consecutive distances the limb is measured at
  double near_px = 0.0;  // [px] its length there
  double far_m = 0.0;    // [m] the farther one
  double far_px = 0.0;   // [px] its length there, >= near_px
};

// Every pair of consecutive measured distances of a limb (by limb, then by
// distance) over which the limb does not shrink.
std::vector<LimbGrowth> LimbsNotShrinkingWithDistance(const CalibrationProfile& profile);

// Index of the person with the largest box area (the one standing in front
// of the camera); nullopt for no people.
std::optional<std::size_t> LargestPersonIndex(std::span<const core::Person> people);

}  // namespace pmf::geometry
