#include "pmf/social/attention.h"

#include <algorithm>
#include <cmath>

namespace pmf::social {
namespace {

using core::KeypointId;

double Clamp01(double value) { return std::clamp(value, 0.0, 1.0); }

}  // namespace

core::Status AttentionConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("attention.min_keypoint_score must be in [0, 1)");
  }
  if (!(frontal_yaw >= 0.0 && yaw_band > 0.0 && pitch_band > 0.0 && std::isfinite(level_pitch) &&
        std::isfinite(frontal_yaw + yaw_band + pitch_band))) {
    return absl::InvalidArgumentError(
        "attention.frontal_yaw must be >= 0, yaw_band and pitch_band > 0, level_pitch finite");
  }
  if (!(min_score > 0.0 && min_score <= 1.0)) {
    return absl::InvalidArgumentError("attention.min_score must be in (0, 1]");
  }
  if (!(tolerance_deg > 0.0 && tolerance_deg < 90.0)) {
    return absl::InvalidArgumentError("attention.tolerance_deg must be in (0, 90)");
  }
  if (!(mesh_min_eye_distance_px >= 0.0 && std::isfinite(mesh_min_eye_distance_px))) {
    return absl::InvalidArgumentError(
        "attention.mesh_min_eye_distance_px must be >= 0 (0 = the mesh for every face)");
  }
  if (!(mesh_crop_eye_distances >= 1.0 && mesh_crop_eye_distances <= 10.0)) {
    return absl::InvalidArgumentError("attention.mesh_crop_eye_distances must be in [1, 10]");
  }
  if (!(mesh_min_face_flag >= 0.0 && mesh_min_face_flag < 1.0)) {
    return absl::InvalidArgumentError("attention.mesh_min_face_flag must be in [0, 1)");
  }
  if (mesh_passes != 1 && mesh_passes != 2) {
    return absl::InvalidArgumentError("attention.mesh_passes must be 1 or 2");
  }
  if (!(mesh_recrop_min_move >= 0.0 && mesh_recrop_min_move <= 1.0)) {
    return absl::InvalidArgumentError(
        "attention.mesh_recrop_min_move must be in [0, 1] crop sides (0 = always a second pass)");
  }
  return absl::OkStatus();
}

std::optional<Attention> EstimateAttention(const core::Person& person,
                                           const AttentionConfig& config) {
  const float min_score = config.min_keypoint_score;
  const auto seen = [&](KeypointId id) { return person.at(id).score > min_score; };
  if (!seen(KeypointId::kNose) && !seen(KeypointId::kLeftEye) && !seen(KeypointId::kRightEye) &&
      !seen(KeypointId::kLeftEar) && !seen(KeypointId::kRightEar)) {
    return std::nullopt;
  }
  if (!seen(KeypointId::kNose) || !seen(KeypointId::kLeftEye) || !seen(KeypointId::kRightEye)) {
    return Attention{};  // a back or a profile: not facing the camera
  }
  const core::Keypoint& nose = person.at(KeypointId::kNose);
  const core::Keypoint& left_eye = person.at(KeypointId::kLeftEye);
  const core::Keypoint& right_eye = person.at(KeypointId::kRightEye);
  const double eye_distance = std::hypot(left_eye.x - right_eye.x, left_eye.y - right_eye.y);
  if (!(eye_distance > 0.0)) return Attention{};
  const double mid_x = (left_eye.x + right_eye.x) * 0.5;
  const double mid_y = (left_eye.y + right_eye.y) * 0.5;

  const double yaw = std::abs(nose.x - mid_x) / (eye_distance * 0.5);
  const double frontal = Clamp01(1.0 - (yaw - config.frontal_yaw) / config.yaw_band);

  double level = 1.0;
  if (seen(KeypointId::kLeftEar) && seen(KeypointId::kRightEar)) {
    const double ear_y =
        (person.at(KeypointId::kLeftEar).y + person.at(KeypointId::kRightEar).y) * 0.5;
    const double pitch = (ear_y - mid_y) / eye_distance;
    level = Clamp01((pitch - config.level_pitch) / config.pitch_band);
  }
  Attention attention;
  attention.score = frontal * level;
  attention.attending = attention.score >= config.min_score;
  return attention;
}

Attention AttentionFromHead(const HeadAngles& head, const AttentionConfig& config) {
  Attention attention;
  attention.score = Clamp01(1.0 - head.off_camera_deg / (2.0 * config.tolerance_deg));
  attention.attending = head.off_camera_deg <= config.tolerance_deg;
  attention.source = AttentionSource::kFaceMesh;
  attention.head = head;
  attention.tolerance_deg = config.tolerance_deg;
  return attention;
}

}  // namespace pmf::social
