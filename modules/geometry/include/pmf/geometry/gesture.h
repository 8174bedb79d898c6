// Arm gestures per arm (reference.md 3.4): pointing toward image left/right,
// calling (hand raised), arms crossed. Frames: image pixels, y down. Gestures
// are for the person's own arms; POINTING_LEFT/RIGHT name the image side,
// i.e. the robot's left/right, whichever arm points.
#pragma once

#include <string_view>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

enum class Gesture { kUndefined, kPointingLeft, kPointingRight, kCall, kCrossed };

// "undefined", "pointing_left", "pointing_right", "call", "crossed".
std::string_view GestureName(Gesture gesture);

struct ArmGestures {
  Gesture left_arm = Gesture::kUndefined;   // the person's own left arm
  Gesture right_arm = Gesture::kUndefined;  // the person's own right arm
};

struct GestureConfig {
  float min_keypoint_score = kDefaultMinKeypointScore;
  // A pointing arm is stretched: shoulder-to-wrist distance at least this
  // share of upper arm + forearm (1 = fully straight; 0.8 ~ elbow at 105 deg).
  // The original only compared x coordinates, so a bent arm resting on a
  // hip "pointed".
  double min_pointing_extension = 0.8;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_keypoint_score", min_keypoint_score);
    f("min_pointing_extension", min_pointing_extension);
  }
  core::Status Validate() const;
};

ArmGestures ClassifyGestures(const core::Person& person, const GestureConfig& config);

}  // namespace pmf::geometry
