#include "pmf/geometry/ground_contact.h"

#include <cmath>

namespace pmf::geometry {
namespace {

using core::KeypointId;

// [px] The width the ankle row noise is stated at.
constexpr double kNoiseReferenceWidthPx = 640.0;

bool InsideImage(const core::Keypoint& keypoint, const CameraModel& camera) {
  return std::isfinite(keypoint.x) && std::isfinite(keypoint.y) && keypoint.x >= 0.0f &&
         keypoint.y >= 0.0f && keypoint.x <= static_cast<float>(camera.image_width) &&
         keypoint.y <= static_cast<float>(camera.image_height);
}

}  // namespace

std::optional<GroundContact> EstimateGroundContact(const core::Person& person,
                                                   const CameraModel& camera,
                                                   const GroundContactParams& params) {
  if (!camera.Validate().ok()) return std::nullopt;
  const double height_above_ankle = camera.height_m - kAnkleHeightM;
  if (!(height_above_ankle > 0.0)) return std::nullopt;
  const core::Person level = Levelled(person, camera);
  const double f = camera.FocalLengthPx();
  const double cx = camera.CentreXPx();
  const double cy = camera.CentreYPx();

  std::optional<KeypointId> lowest;
  for (KeypointId id : {KeypointId::kLeftAnkle, KeypointId::kRightAnkle}) {
    // The image bounds apply to the raw keypoint: that is where the network
    // saw (or guessed) it.
    const core::Keypoint& raw = person.at(id);
    const core::Keypoint& seen = level.at(id);
    if (!(raw.score > params.min_ankle_score) || !(seen.score > 0.0f)) continue;
    if (!InsideImage(raw, camera)) continue;
    if (!lowest || seen.y > level.at(*lowest).y) lowest = id;
  }
  if (!lowest) return std::nullopt;
  const core::Keypoint& ankle = level.at(*lowest);
  const double below_horizon_px = ankle.y - cy;
  if (!(below_horizon_px >= 1.0)) return std::nullopt;

  const double d = below_horizon_px / f;  // ray slope below the horizontal
  const double side = (ankle.x - cx) / f;
  GroundContact contact;
  contact.ankle = *lowest;
  contact.distance_m = height_above_ankle * std::sqrt(1.0 + side * side) / d;
  const double row_sd_px =
      params.ankle_row_sd_px_at_640 * camera.image_width / kNoiseReferenceWidthPx;
  const double horizon_sd_px = f * (1.0 + d * d) * params.pitch_sd_rad;
  contact.sd_m = contact.distance_m / below_horizon_px * std::hypot(row_sd_px, horizon_sd_px);
  if (!std::isfinite(contact.distance_m) || !std::isfinite(contact.sd_m)) return std::nullopt;
  return contact;
}

}  // namespace pmf::geometry
