// Plain value types for what the pipeline says about one person.
// Image coordinates are pixels of the original image, origin top-left,
// x to the right, y down.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

namespace pmf::core {

// COCO-17 order (what MoveNet emits), then the derived neck.
enum class KeypointId : int {
  kNose = 0,
  kLeftEye,
  kRightEye,
  kLeftEar,
  kRightEar,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kLeftAnkle,
  kRightAnkle,
  kNeck,  // mid-shoulder point; not a network output
};

inline constexpr std::size_t kNumCocoKeypoints = 17;
inline constexpr std::size_t kNumKeypoints = 18;

// "nose", "left_eye", ... "neck": the names used on the wire and in labels.
std::string_view KeypointName(KeypointId id);
// Inverse of KeypointName; returns false for an unknown name.
bool KeypointFromName(std::string_view name, KeypointId* id);

struct Keypoint {
  float x = 0.0f;      // [px]
  float y = 0.0f;      // [px]
  float score = 0.0f;  // [0, 1] network confidence
};

// [px] The straight-line distance between two keypoints in the image
// (computed in float, the keypoints' precision).
inline double KeypointDistance(const Keypoint& a, const Keypoint& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

struct Box {
  float x = 0.0f;       // [px] left
  float y = 0.0f;       // [px] top
  float width = 0.0f;   // [px]
  float height = 0.0f;  // [px]
};

// Intersection over union in [0, 1]; 0 when the boxes do not overlap or
// both are empty.
double IntersectionOverUnion(const Box& a, const Box& b);

struct Person {
  std::array<Keypoint, kNumKeypoints> keypoints{};
  Box bbox;
  float score = 0.0f;  // [0, 1] person-centre confidence

  const Keypoint& at(KeypointId id) const { return keypoints[static_cast<std::size_t>(id)]; }
  Keypoint& at(KeypointId id) { return keypoints[static_cast<std::size_t>(id)]; }
};

}  // namespace pmf::core
