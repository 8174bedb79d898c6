// Engagement zones and waving: the social cues that need a person's recent
// frames (one track of a stream), as Pepper's NAOqi offers them
// (ALEngagementZones: 1.5 m, 2.5 m, 90 degrees; waving detection).
#pragma once

#include <cstdint>
#include <span>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/gesture.h"
#include "pmf/geometry/limbs.h"

namespace pmf::social {

// Zone 1: nearer than `near_m` and within `half_angle_deg` of the optical
// axis; zone 2: nearer than `far_m` within that angle; zone 3: anywhere else
// seen. A person must cross a boundary by `hysteresis_m` (distance) or
// `hysteresis_deg` (angle) to change zone, so that one standing on it does
// not flicker between two (MoveNet's noise moves a 3 m distance by ~5 cm).
struct EngagementConfig {
  double near_m = 1.5;           // [m] NAOqi's first distance
  double far_m = 2.5;            // [m] NAOqi's second distance
  double half_angle_deg = 45.0;  // [deg] NAOqi's 90 degrees, either side
  double hysteresis_m = 0.1;     // [m]
  double hysteresis_deg = 3.0;   // [deg]
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("near_m", near_m);
    f("far_m", far_m);
    f("half_angle_deg", half_angle_deg);
    f("hysteresis_m", hysteresis_m);
    f("hysteresis_deg", hysteresis_deg);
  }
  core::Status Validate() const;
};

// The zone of a person at `distance_m`, `bearing_rad` who was in `previous`
// (0 = not known: no hysteresis).
int EngagementZone(double distance_m, double bearing_rad, int previous,
                   const EngagementConfig& config);

// One frame of a track for waving: its time and its body keypoints.
struct ArmFrame {
  std::int64_t t_ms = 0;
  core::Person body;
  geometry::ArmGestures gestures;
};

// Waving is a hand held up over time, as opposed to a single raised hand:
// over the frames of the last `window_ms`, one arm either
//   calls (GESTURE_CALL) on at least `sustained_share` of the frames, the
//   frames spanning at least `min_span_ms`, or
//   has its wrist above the shoulder on at least `raised_share` of them and
//   swings: the wrist's sideways offset from the elbow, in forearm lengths,
//   turns back at least `min_reversals` times by at least `min_swing` each.
struct WavingConfig {
  float min_keypoint_score = geometry::kDefaultMinKeypointScore;
  std::int64_t window_ms = 2000;    // [ms] frames looked at
  std::int64_t min_span_ms = 1000;  // [ms] a waving hand is up at least this long
  double sustained_share = 0.8;     // of the window's frames calling
  double raised_share = 0.6;        // of the window's frames with the wrist up
  int min_reversals = 2;            // a wave goes out and back at least once
  double min_swing = 0.25;          // [forearm lengths] between turning points
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_keypoint_score", min_keypoint_score);
    f("window_ms", window_ms);
    f("min_span_ms", min_span_ms);
    f("sustained_share", sustained_share);
    f("raised_share", raised_share);
    f("min_reversals", min_reversals);
    f("min_swing", min_swing);
  }
  core::Status Validate() const;
};

// `frames` oldest first, the newest is "now".
bool IsWaving(std::span<const ArmFrame> frames, const WavingConfig& config);

}  // namespace pmf::social
