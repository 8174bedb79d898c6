#include "pmf/color/clothing_region.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace pmf::color {
namespace {

using core::KeypointId;

// Drillis-Contini segment proportions (see the header), as ratios.
constexpr float kHipSpanPerShoulderSpan = 0.191f / 0.259f;               // 0.737
constexpr float kTorsoPerShoulderSpan = (0.818f - 0.530f) / 0.259f;      // 1.112
constexpr float kHipSpanPerTorso = 0.191f / (0.818f - 0.530f);           // 0.663
constexpr float kThighPerTorso = (0.530f - 0.285f) / (0.818f - 0.530f);  // 0.851
constexpr float kThighPerHipSpan = (0.530f - 0.285f) / 0.191f;           // 1.283

// reference.md 3.5: the shirt box is centre +- (0.4 width, 0.35 height).
constexpr float kShirtHalfWidthPerHipSpan = 0.4f;
constexpr float kShirtHalfHeightPerTorso = 0.35f;

bool Seen(const core::Person& person, KeypointId id, float min_score) {
  return person.at(id).score > min_score;
}

cv::Point2f At(const core::Person& person, KeypointId id) {
  return {person.at(id).x, person.at(id).y};
}

float Distance(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::optional<cv::Point2f> Neck(const core::Person& person, float min_score) {
  if (Seen(person, KeypointId::kNeck, min_score)) return At(person, KeypointId::kNeck);
  if (Seen(person, KeypointId::kLeftShoulder, min_score) &&
      Seen(person, KeypointId::kRightShoulder, min_score)) {
    return (At(person, KeypointId::kLeftShoulder) + At(person, KeypointId::kRightShoulder)) * 0.5f;
  }
  return std::nullopt;
}

std::optional<float> ShoulderSpan(const core::Person& person, float min_score) {
  if (!Seen(person, KeypointId::kLeftShoulder, min_score) ||
      !Seen(person, KeypointId::kRightShoulder, min_score)) {
    return std::nullopt;
  }
  return Distance(At(person, KeypointId::kLeftShoulder), At(person, KeypointId::kRightShoulder));
}

// The image-clipped box, or nothing when less than kMinRegionSidePx remains.
std::optional<core::Box> Clip(float x0, float y0, float x1, float y1, cv::Size image_size) {
  x0 = std::max(x0, 0.0f);
  y0 = std::max(y0, 0.0f);
  x1 = std::min(x1, static_cast<float>(image_size.width));
  y1 = std::min(y1, static_cast<float>(image_size.height));
  if (!(x1 - x0 >= kMinRegionSidePx) || !(y1 - y0 >= kMinRegionSidePx)) return std::nullopt;
  return core::Box{x0, y0, x1 - x0, y1 - y0};
}

// What the original's shirt formula needs, measured or estimated.
struct Torso {
  cv::Point2f neck;
  float hip_centre_x = 0.0f;
  float right_hip_y = 0.0f;
  float left_hip_y = 0.0f;
  float hip_span = 0.0f;  // [px] |Lhip.x - Rhip.x|
};

std::optional<Torso> EstimateTorso(const core::Person& person, float min_score) {
  const std::optional<cv::Point2f> neck = Neck(person, min_score);
  if (!neck) return std::nullopt;
  const bool left = Seen(person, KeypointId::kLeftHip, min_score);
  const bool right = Seen(person, KeypointId::kRightHip, min_score);
  const std::optional<float> shoulder_span = ShoulderSpan(person, min_score);
  Torso torso{.neck = *neck};
  if (left && right) {
    const cv::Point2f l = At(person, KeypointId::kLeftHip), r = At(person, KeypointId::kRightHip);
    torso.hip_centre_x = (l.x + r.x) / 2.0f;
    torso.right_hip_y = r.y;
    torso.left_hip_y = l.y;
    torso.hip_span = std::max(std::fabs(l.x - r.x), kMinHipSpanPerTorso * std::fabs(neck->y - r.y));
  } else if (left || right) {
    const cv::Point2f hip = At(person, left ? KeypointId::kLeftHip : KeypointId::kRightHip);
    torso.hip_centre_x = (neck->x + hip.x) / 2.0f;
    torso.right_hip_y = torso.left_hip_y = hip.y;
    torso.hip_span = shoulder_span ? kHipSpanPerShoulderSpan * *shoulder_span
                                   : kHipSpanPerTorso * std::fabs(neck->y - hip.y);
  } else if (shoulder_span) {
    torso.hip_centre_x = neck->x;
    torso.right_hip_y = torso.left_hip_y = neck->y + kTorsoPerShoulderSpan * *shoulder_span;
    torso.hip_span = kHipSpanPerShoulderSpan * *shoulder_span;
  } else {
    return std::nullopt;
  }
  return torso;
}

struct LegPatch {
  cv::Point2f centre;
  float side = 0.0f;        // [px]
  float confidence = 0.0f;  // min score of the keypoints it comes from
};

std::optional<LegPatch> MeasuredThigh(const core::Person& person, KeypointId hip_id,
                                      KeypointId knee_id, float min_score) {
  if (!Seen(person, hip_id, min_score) || !Seen(person, knee_id, min_score)) return std::nullopt;
  const cv::Point2f hip = At(person, hip_id), knee = At(person, knee_id);
  return LegPatch{(hip + knee) * 0.5f, kThighPatchPerLength * Distance(hip, knee),
                  std::min(person.at(hip_id).score, person.at(knee_id).score)};
}

// Knees unseen: the thigh hangs straight down from each seen hip.
std::vector<LegPatch> EstimatedThighs(const core::Person& person, float min_score) {
  const bool left = Seen(person, KeypointId::kLeftHip, min_score);
  const bool right = Seen(person, KeypointId::kRightHip, min_score);
  if (!left && !right) return {};
  const cv::Point2f l = At(person, KeypointId::kLeftHip), r = At(person, KeypointId::kRightHip);
  const float hip_y = left && right ? (l.y + r.y) / 2.0f : (left ? l.y : r.y);
  float thigh = 0.0f;
  if (const std::optional<cv::Point2f> neck = Neck(person, min_score)) {
    thigh = kThighPerTorso * std::fabs(hip_y - neck->y);
  } else if (left && right) {
    thigh = kThighPerHipSpan * Distance(l, r);
  } else {
    return {};
  }
  std::vector<LegPatch> patches;
  for (const KeypointId id : {KeypointId::kLeftHip, KeypointId::kRightHip}) {
    if (!Seen(person, id, min_score)) continue;
    const cv::Point2f hip = At(person, id);
    patches.push_back(
        {{hip.x, hip.y + thigh / 2.0f}, kThighPatchPerLength * thigh, person.at(id).score});
  }
  return patches;
}

struct Extent {
  float x0, y0, x1, y1;
};

Extent Square(const LegPatch& patch) {
  const float half = patch.side / 2.0f;
  return {patch.centre.x - half, patch.centre.y - half, patch.centre.x + half,
          patch.centre.y + half};
}

// Union of two touching patches, else the more confident one (ties: the first).
Extent ChoosePatch(const std::vector<LegPatch>& patches) {
  Extent chosen = Square(patches[0]);
  if (patches.size() < 2) return chosen;
  const Extent other = Square(patches[1]);
  const bool touch = chosen.x0 <= other.x1 && other.x0 <= chosen.x1 && chosen.y0 <= other.y1 &&
                     other.y0 <= chosen.y1;
  if (touch) {
    return {std::min(chosen.x0, other.x0), std::min(chosen.y0, other.y0),
            std::max(chosen.x1, other.x1), std::max(chosen.y1, other.y1)};
  }
  return patches[1].confidence > patches[0].confidence ? other : chosen;
}

}  // namespace

std::optional<core::Box> ShirtRegion(const core::Person& person, cv::Size image_size,
                                     float min_keypoint_score) {
  const std::optional<Torso> torso = EstimateTorso(person, min_keypoint_score);
  if (!torso) return std::nullopt;
  const float centre_x = torso->hip_centre_x;
  const float centre_y = (2.0f * torso->neck.y + torso->right_hip_y + torso->left_hip_y) / 4.0f;
  const float half_width = kShirtHalfWidthPerHipSpan * torso->hip_span;
  const float half_height =
      kShirtHalfHeightPerTorso * std::fabs(torso->neck.y - torso->right_hip_y);
  return Clip(centre_x - half_width, centre_y - half_height, centre_x + half_width,
              centre_y + half_height, image_size);
}

std::optional<core::Box> TrouserRegion(const core::Person& person, cv::Size image_size,
                                       float min_keypoint_score) {
  std::vector<LegPatch> patches;
  for (const auto& [hip, knee] : {std::pair{KeypointId::kLeftHip, KeypointId::kLeftKnee},
                                  std::pair{KeypointId::kRightHip, KeypointId::kRightKnee}}) {
    if (auto patch = MeasuredThigh(person, hip, knee, min_keypoint_score))
      patches.push_back(*patch);
  }
  if (patches.empty()) patches = EstimatedThighs(person, min_keypoint_score);
  if (patches.empty()) return std::nullopt;
  // A small person's thigh patch is grown to the smallest region the colour
  // stage reads rather than dropped: at 4 px it still fits a thigh about
  // 7 px wide (a walker ~80 px tall), the half-diagonal 2.8 px inside it.
  for (LegPatch& patch : patches) patch.side = std::max(patch.side, kMinRegionSidePx);
  const Extent extent = ChoosePatch(patches);
  return Clip(extent.x0, extent.y0, extent.x1, extent.y1, image_size);
}

cv::Rect PixelRect(const core::Box& box, cv::Size image_size) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) ||
      !std::isfinite(box.height)) {
    return {};
  }
  const auto width = static_cast<float>(image_size.width);
  const auto height = static_cast<float>(image_size.height);
  const int x0 = static_cast<int>(std::floor(std::clamp(box.x, 0.0f, width)));
  const int y0 = static_cast<int>(std::floor(std::clamp(box.y, 0.0f, height)));
  const int x1 = static_cast<int>(std::ceil(std::clamp(box.x + box.width, 0.0f, width)));
  const int y1 = static_cast<int>(std::ceil(std::clamp(box.y + box.height, 0.0f, height)));
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace pmf::color
