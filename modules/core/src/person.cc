#include "pmf/core/person.h"

#include <algorithm>

namespace pmf::core {
namespace {
constexpr std::array<std::string_view, kNumKeypoints> kNames = {
    "nose",           "left_eye",   "right_eye",   "left_ear",   "right_ear",   "left_shoulder",
    "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip",
    "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle", "neck"};
}  // namespace

std::string_view KeypointName(KeypointId id) {
  const auto index = static_cast<std::size_t>(id);
  return index < kNames.size() ? kNames[index] : std::string_view("unknown");
}

double IntersectionOverUnion(const Box& a, const Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.x + a.width, b.x + b.width);
  const double y1 = std::min(a.y + a.height, b.y + b.height);
  const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double uni = double{a.width} * a.height + double{b.width} * b.height - inter;
  return uni <= 0.0 ? 0.0 : inter / uni;
}

bool KeypointFromName(std::string_view name, KeypointId* id) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) {
      *id = static_cast<KeypointId>(i);
      return true;
    }
  }
  return false;
}

}  // namespace pmf::core
