// Limbs: the keypoint pairs whose pixel lengths the position stage compares
// with a calibration profile, and the small keypoint queries every geometry
// stage shares (reference.md 3.2).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "pmf/core/person.h"

namespace pmf::geometry {

// Original (reference.md 3.1): a keypoint counts when its score > 0.1.
inline constexpr float kDefaultMinKeypointScore = 0.1f;

// Each side separately; "left"/"right" are the person's own sides. The order
// is the order of calibration profile files and of the original table.
enum class Limb : int {
  kRightFlank = 0,  // neck - right hip
  kLeftFlank,       // neck - left hip
  kRightThigh,      // right hip - right knee
  kLeftThigh,
  kRightCalf,  // right knee - right ankle
  kLeftCalf,
  kRightShoulder,  // neck - right shoulder
  kLeftShoulder,
  kRightArm,  // right shoulder - right elbow
  kLeftArm,
  kRightForearm,  // right elbow - right wrist
  kLeftForearm,
  kNeckToNose,
  kRightNoseToEye,
  kLeftNoseToEye,
  kRightEyeToEar,
  kLeftEyeToEar,
};
inline constexpr std::size_t kNumLimbs = 17;

struct LimbEnds {
  core::KeypointId from;
  core::KeypointId to;
};

// "right_flank", "left_thigh", "neck_to_nose", ... (position.reference_limb).
std::string_view LimbName(Limb limb);
// Inverse of LimbName; false for an unknown name.
bool LimbFromName(std::string_view name, Limb* limb);
LimbEnds EndsOf(Limb limb);
// Face limbs (nose-eye, eye-ear) are used for distance only when no body limb is seen.
bool IsFaceLimb(Limb limb);
// All limbs in enum order, for range-for loops.
const std::array<Limb, kNumLimbs>& AllLimbs();

// True when the keypoint's score is above `min_score`.
inline bool Visible(const core::Person& person, core::KeypointId id, float min_score) {
  return person.at(id).score > min_score;
}

// [px] Euclidean length of the limb in the image; nullopt unless both ends are visible.
std::optional<float> LimbLength(const core::Person& person, Limb limb, float min_score);

}  // namespace pmf::geometry
