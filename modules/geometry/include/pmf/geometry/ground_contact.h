// Distance along the floor from where a person's feet stand on it: the
// second, body-size-free distance estimate of the position stage.
//
// A point at height Y above the floor seen by a level camera whose optical
// centre is h above the floor lies on the ray ((u - cx)/f, (v - cy)/f, 1)
// (x right, y down, z forward). The ray reaches height Y at t = (h - Y) / d,
// d = (v - cy)/f, so the point is t forward and t (u - cx)/f to the side:
//   D = (h - Y) sqrt(1 + ((u - cx)/f)^2) / d.
// The point used is the ankle joint (MoveNet's ankle keypoint), the lower of
// the two in the image (a lifted foot is higher), at Y = kAnkleHeightM: the
// foot below the ankle is taken from body proportions, not measured. A pitched
// camera's image is levelled first (camera.h, Levelled).
//
// Error model: the row error da [px] moves D by D da / (v - cy), i.e.
//   sd(D) = D^2 / (f (h - Y)) * sqrt(sd_row^2 + (f (1 + d^2) sd_pitch)^2),
// growing with the square of the distance (the limb estimate's error grows
// with the distance itself), from keypoint noise on the ankle row (sd_row)
// and an error in the horizon's row: the camera's pitch, a slanted floor, a
// principal point off the image centre (sd_pitch [rad]; 1 px at the centre
// = 1/f rad). Constants and figures: docs/calibration.md.
#pragma once

#include <optional>

#include "pmf/core/person.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/default_profile.h"

namespace pmf::geometry {

// [m] The ankle joint centre above the floor under the sole: 0.039 of stature
// (Drillis & Contini via Winter, "Biomechanics and Motor Control of Human
// Movement", fig. 4.1), 6.6 cm for the 1.70 m average adult; a 1.50 m or 1.90
// m adult's differs by 0.8 cm, 0.7 % of the 1.08 m below a Pepper camera.
inline constexpr double kAnkleHeightM = kAnkleHeightOfStature * kAverageAdultStatureM;

struct GroundContactParams {
  // An ankle counts above this score: MoveNet places legs hidden behind a
  // table or out of frame anyway, scored 0.1-0.2, while seen ones mostly score
  // above 0.3 (the body height's threshold, stature.h).
  float min_ankle_score = 0.3f;
  // [px] Keypoint noise of the ankle's row on a 640 px wide image, scaled
  // with the image width (MoveNet sees every image at the same input size).
  double ankle_row_sd_px_at_640 = 2.0;
  // [rad] Uncertainty of the horizon's row, as an angle (see above).
  double pitch_sd_rad = DegToRad(1.0);
};

struct GroundContact {
  double distance_m = 0.0;  // [m] along the floor, from below the camera to the ankle
  double sd_m = 0.0;        // [m] standard deviation by the error model above
  core::KeypointId ankle = core::KeypointId::kLeftAnkle;  // the ankle whose row gave it
};

// The ground contact distance of `person` seen through `camera` (pitched or
// level), or nullopt when no ankle scores above the threshold inside the image
// (a guessed ankle beyond the image edge is no floor contact), the camera
// height is not above the ankle, or the ankle is less than 1 px below the
// horizon (the distance would be unbounded).
std::optional<GroundContact> EstimateGroundContact(const core::Person& person,
                                                   const CameraModel& camera,
                                                   const GroundContactParams& params);

}  // namespace pmf::geometry
