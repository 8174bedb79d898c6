#include "pmf/geometry/limbs.h"

#include <cmath>

namespace pmf::geometry {
namespace {

using core::KeypointId;

struct LimbInfo {
  std::string_view name;
  LimbEnds ends;
};

// Indexed by Limb.
constexpr std::array<LimbInfo, kNumLimbs> kLimbs = {{
    {"right_flank", {KeypointId::kNeck, KeypointId::kRightHip}},
    {"left_flank", {KeypointId::kNeck, KeypointId::kLeftHip}},
    {"right_thigh", {KeypointId::kRightHip, KeypointId::kRightKnee}},
    {"left_thigh", {KeypointId::kLeftHip, KeypointId::kLeftKnee}},
    {"right_calf", {KeypointId::kRightKnee, KeypointId::kRightAnkle}},
    {"left_calf", {KeypointId::kLeftKnee, KeypointId::kLeftAnkle}},
    {"right_shoulder", {KeypointId::kNeck, KeypointId::kRightShoulder}},
    {"left_shoulder", {KeypointId::kNeck, KeypointId::kLeftShoulder}},
    {"right_arm", {KeypointId::kRightShoulder, KeypointId::kRightElbow}},
    {"left_arm", {KeypointId::kLeftShoulder, KeypointId::kLeftElbow}},
    {"right_forearm", {KeypointId::kRightElbow, KeypointId::kRightWrist}},
    {"left_forearm", {KeypointId::kLeftElbow, KeypointId::kLeftWrist}},
    {"neck_to_nose", {KeypointId::kNeck, KeypointId::kNose}},
    {"right_nose_to_eye", {KeypointId::kNose, KeypointId::kRightEye}},
    {"left_nose_to_eye", {KeypointId::kNose, KeypointId::kLeftEye}},
    {"right_eye_to_ear", {KeypointId::kRightEye, KeypointId::kRightEar}},
    {"left_eye_to_ear", {KeypointId::kLeftEye, KeypointId::kLeftEar}},
}};

constexpr std::array<Limb, kNumLimbs> MakeAllLimbs() {
  std::array<Limb, kNumLimbs> limbs{};
  for (std::size_t i = 0; i < kNumLimbs; ++i) limbs[i] = static_cast<Limb>(i);
  return limbs;
}
constexpr std::array<Limb, kNumLimbs> kAllLimbs = MakeAllLimbs();

}  // namespace

std::string_view LimbName(Limb limb) { return kLimbs[static_cast<std::size_t>(limb)].name; }

bool LimbFromName(std::string_view name, Limb* limb) {
  for (std::size_t i = 0; i < kNumLimbs; ++i) {
    if (kLimbs[i].name == name) {
      *limb = static_cast<Limb>(i);
      return true;
    }
  }
  return false;
}

LimbEnds EndsOf(Limb limb) { return kLimbs[static_cast<std::size_t>(limb)].ends; }

bool IsFaceLimb(Limb limb) {
  return limb == Limb::kRightNoseToEye || limb == Limb::kLeftNoseToEye ||
         limb == Limb::kRightEyeToEar || limb == Limb::kLeftEyeToEar;
}

const std::array<Limb, kNumLimbs>& AllLimbs() { return kAllLimbs; }

std::optional<float> LimbLength(const core::Person& person, Limb limb, float min_score) {
  const LimbEnds ends = EndsOf(limb);
  if (!Visible(person, ends.from, min_score) || !Visible(person, ends.to, min_score)) {
    return std::nullopt;
  }
  const core::Keypoint& a = person.at(ends.from);
  const core::Keypoint& b = person.at(ends.to);
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace pmf::geometry
