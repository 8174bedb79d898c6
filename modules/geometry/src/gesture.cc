#include "pmf/geometry/gesture.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pmf::geometry {
namespace {

using core::KeypointId;

struct ArmIds {
  KeypointId shoulder, elbow, wrist, ear;
};
constexpr ArmIds kLeftArm = {KeypointId::kLeftShoulder, KeypointId::kLeftElbow,
                             KeypointId::kLeftWrist, KeypointId::kLeftEar};
constexpr ArmIds kRightArm = {KeypointId::kRightShoulder, KeypointId::kRightElbow,
                              KeypointId::kRightWrist, KeypointId::kRightEar};

struct Arm {
  core::Keypoint shoulder, elbow, wrist;
};

std::optional<Arm> VisibleArm(const core::Person& person, const ArmIds& ids, float min_score) {
  if (!Visible(person, ids.shoulder, min_score) || !Visible(person, ids.elbow, min_score) ||
      !Visible(person, ids.wrist, min_score)) {
    return std::nullopt;
  }
  return Arm{person.at(ids.shoulder), person.at(ids.elbow), person.at(ids.wrist)};
}

// Original: forearm mostly horizontal (|dx| > |dy|), upper arm |dx| > 0.5 |dy|,
// elbow and wrist both beyond the shoulder on one image side. pmf adds that the
// arm is stretched (GestureConfig::min_pointing_extension).
Gesture Pointing(const Arm& arm, const GestureConfig& config) {
  const double forearm_dx = arm.wrist.x - arm.elbow.x;
  const double forearm_dy = arm.wrist.y - arm.elbow.y;
  const double upper_dx = arm.elbow.x - arm.shoulder.x;
  const double upper_dy = arm.elbow.y - arm.shoulder.y;
  if (std::abs(forearm_dx) <= std::abs(forearm_dy)) return Gesture::kUndefined;
  if (std::abs(upper_dx) <= 0.5 * std::abs(upper_dy)) return Gesture::kUndefined;
  const double reach = core::KeypointDistance(arm.shoulder, arm.wrist);
  const double length = core::KeypointDistance(arm.shoulder, arm.elbow) +
                        core::KeypointDistance(arm.elbow, arm.wrist);
  if (length <= 0.0 || reach < config.min_pointing_extension * length) return Gesture::kUndefined;
  if (arm.elbow.x > arm.shoulder.x && arm.wrist.x > arm.elbow.x) return Gesture::kPointingRight;
  if (arm.elbow.x < arm.shoulder.x && arm.wrist.x < arm.elbow.x) return Gesture::kPointingLeft;
  return Gesture::kUndefined;
}

// [shoulder widths, or upper arms when longer] A wrist below the eyes and
// nearer the nose than this is a hand at the face, not a raised hand: a
// finger at the lips, a hand at the chin, a phone at the ear. Measured on
// face-api sample2.jpg: the left woman's finger at her lips puts the wrist
// 0.40 shoulder widths from the nose; a hand raised to call beside the head is
// out by a forearm (~0.8 shoulder widths).
constexpr double kHandAtFaceReach = 0.5;

bool HandAtFace(const Arm& arm, const core::Person& person, float min_score) {
  // A hand brought to the face hangs from an elbow below the shoulder; an
  // elbow raised with the hand by the ear is a call (and so, then, is a
  // bottle tipped up to the mouth with the elbow high).
  if (arm.elbow.y <= arm.shoulder.y) return false;
  if (!Visible(person, KeypointId::kNose, min_score)) return false;
  const core::Keypoint& nose = person.at(KeypointId::kNose);
  double eye_y = nose.y;
  int eyes = 0;
  double eye_sum = 0.0;
  for (const KeypointId eye : {KeypointId::kLeftEye, KeypointId::kRightEye}) {
    if (Visible(person, eye, min_score)) {
      eye_sum += person.at(eye).y;
      ++eyes;
    }
  }
  if (eyes > 0) eye_y = eye_sum / eyes;
  if (arm.wrist.y <= eye_y) return false;  // at or above the eyes: raised
  double scale = core::KeypointDistance(arm.shoulder, arm.elbow);
  if (Visible(person, KeypointId::kLeftShoulder, min_score) &&
      Visible(person, KeypointId::kRightShoulder, min_score)) {
    scale = std::max(scale, core::KeypointDistance(person.at(KeypointId::kLeftShoulder),
                                                   person.at(KeypointId::kRightShoulder)));
  }
  return core::KeypointDistance(arm.wrist, nose) < kHandAtFaceReach * scale;
}

// Original: forearm mostly vertical and the wrist above the shoulder, or the
// elbow above the nose (else the arm's ear). pmf also needs the hand above the
// elbow (a hanging forearm is vertical too) and clearly above the shoulder, by
// a fifth of the upper arm: hands holding a ball or a phone at chest height
// reach the shoulder line within keypoint noise (opencv basketball1.png); and
// the hand away from the face (HandAtFace).
bool Calling(const Arm& arm, const core::Person& person, const ArmIds& ids, float min_score) {
  const double forearm_dx = arm.wrist.x - arm.elbow.x;
  const double forearm_dy = arm.wrist.y - arm.elbow.y;
  if (std::abs(forearm_dy) <= std::abs(forearm_dx) || forearm_dy >= 0.0) return false;
  const double margin = 0.2 * core::KeypointDistance(arm.shoulder, arm.elbow);
  const auto elbow_above_head = [&] {
    if (Visible(person, KeypointId::kNose, min_score)) {
      return arm.elbow.y < person.at(KeypointId::kNose).y;
    }
    return Visible(person, ids.ear, min_score) && arm.elbow.y < person.at(ids.ear).y;
  };
  const bool raised = arm.wrist.y < arm.shoulder.y - margin || elbow_above_head();
  return raised && !HandAtFace(arm, person, min_score);
}

// Original: both wrists past their own shoulders toward the body midline. A
// relaxed arm in front of the belly does that too, so pmf needs each wrist past
// the midline itself (the neck), i.e. on the other arm's side, and between
// shoulder and hip height (folded in front of the chest or belly).
bool Crossed(const core::Person& person, float min_score) {
  const auto left = VisibleArm(person, kLeftArm, min_score);
  const auto right = VisibleArm(person, kRightArm, min_score);
  if (!left || !right || !Visible(person, KeypointId::kNeck, min_score)) return false;
  const double mid_x = person.at(KeypointId::kNeck).x;
  // +1 when the left shoulder is on image right (facing the camera), else -1.
  const double left_side = left->shoulder.x > right->shoulder.x ? 1.0 : -1.0;
  const double shoulder_width = std::abs(left->shoulder.x - right->shoulder.x);
  // Past the midline by a tenth of the shoulder width, so noise on a wrist held
  // at the midline does not flip the answer.
  const double margin = 0.1 * shoulder_width;
  const bool left_crossed = (left->wrist.x - mid_x) * left_side < -margin;
  const bool right_crossed = (right->wrist.x - mid_x) * left_side > margin;
  const double shoulder_y = std::max(left->shoulder.y, right->shoulder.y);
  const bool below_shoulders = left->wrist.y > shoulder_y && right->wrist.y > shoulder_y;
  // Hands clasped low in front of the groin also pass the midline: when the
  // hips are seen, folded arms keep the wrists above them.
  bool above_hips = true;
  for (const KeypointId hip : {KeypointId::kLeftHip, KeypointId::kRightHip}) {
    if (Visible(person, hip, min_score)) {
      above_hips =
          above_hips && left->wrist.y < person.at(hip).y && right->wrist.y < person.at(hip).y;
    }
  }
  return left_crossed && right_crossed && below_shoulders && above_hips;
}

Gesture OneArm(const core::Person& person, const ArmIds& ids, const GestureConfig& config) {
  const auto arm = VisibleArm(person, ids, config.min_keypoint_score);
  if (!arm) return Gesture::kUndefined;
  if (Calling(*arm, person, ids, config.min_keypoint_score)) return Gesture::kCall;
  return Pointing(*arm, config);
}

}  // namespace

std::string_view GestureName(Gesture gesture) {
  switch (gesture) {
    case Gesture::kPointingLeft:
      return "pointing_left";
    case Gesture::kPointingRight:
      return "pointing_right";
    case Gesture::kCall:
      return "call";
    case Gesture::kCrossed:
      return "crossed";
    case Gesture::kUndefined:
      break;
  }
  return "undefined";
}

core::Status GestureConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("gestures.min_keypoint_score must be in [0, 1)");
  }
  if (!(min_pointing_extension >= 0.0 && min_pointing_extension <= 1.0)) {
    return absl::InvalidArgumentError("gestures.min_pointing_extension must be in [0, 1]");
  }
  return absl::OkStatus();
}

ArmGestures ClassifyGestures(const core::Person& person, const GestureConfig& config) {
  if (Crossed(person, config.min_keypoint_score)) return {Gesture::kCrossed, Gesture::kCrossed};
  return {OneArm(person, kLeftArm, config), OneArm(person, kRightArm, config)};
}

}  // namespace pmf::geometry
