// Body height (stature) from one camera image.
//
// The camera is at a known height above the floor (CameraModel::height_m;
// Pepper's head camera 1.15 m), its image levelled first when it is pitched
// (camera.h, Levelled), and the person stands on that floor.
// A point at height Y above the floor and depth Z then images at row
//   y = cy + f (h_cam - Y) / Z.
// Two body points whose heights are known fractions of stature H, a low one
// (the ankles, r_low H) and a high one (r_high H), at the same depth Z give two
// such equations in Z and H, and H follows without Z or f:
//   H = h_cam / (r_low + a (r_high - r_low) / (a + e)),
//   a = y_low - cy (pixels below the horizon), e = cy - y_high.
// This is the ground-contact method: it needs the feet in view, but not the
// person's size, so it is not fooled by a tall person looking near (the limb
// length distance of position.h assumes average limbs; a height taken from it
// would be the average adult's again). Standing, the high point is the eyes
// (then the nose, the ears, the shoulders); sitting, the shank is upright, so the
// knees are the high point, at the same share of stature as standing.
// Without the feet in view a standing person's head still gives
//   H = (h_cam + e Z / f) / r_high
// at the position stage's depth Z: size-biased, but weakly when the head is
// near the camera's height (a 1.9 m person comes out ~1.83 m at 1-2 m from
// Pepper's head). Fractions of stature: default_profile.h (Drillis & Contini).
// Lying, or too little of the body seen: no height.
#pragma once

#include <optional>

#include "pmf/core/person.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/limbs.h"
#include "pmf/geometry/position.h"
#include "pmf/geometry/posture.h"

namespace pmf::geometry {

enum class StatureMethod {
  kGroundContact,  // feet and head (standing) or feet and knees (sitting) in view
  kHeadAtDistance  // standing, feet out of view: the head's height at the position's depth
};

struct StatureEstimate {
  double stature_m = 0.0;  // [m] standing height
  StatureMethod method = StatureMethod::kGroundContact;
};

struct StatureConfig {
  // Above the other stages' 0.1: MoveNet places legs hidden behind a table or
  // out of frame anyway, scored 0.1-0.2, while seen ones mostly score above
  // 0.3 (posture.h, full_evidence_score); a guessed ankle would be taken for
  // the floor (face-api sample1's seated women came out 1.23 m at 0.1).
  float min_keypoint_score = 0.3f;
  // [m] estimates outside this range are dropped: a wrong posture or a
  // person on a chair, stairs or another floor (the floor assumption fails).
  double min_stature_m = 0.8;
  double max_stature_m = 2.3;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("stature_min_keypoint_score", min_keypoint_score);
    f("min_stature_m", min_stature_m);
    f("max_stature_m", max_stature_m);
  }
  core::Status Validate() const;
};

// The stature of `person` seen through `camera`, or nullopt. `posture`
// picks the points (standing: head; sitting: knees); `position` is needed
// only by the head-at-distance fallback.
std::optional<StatureEstimate> EstimateStature(const core::Person& person,
                                               const CameraModel& camera, Posture posture,
                                               const std::optional<Position>& position,
                                               const StatureConfig& config);

}  // namespace pmf::geometry
