#include "pmf/social/engagement.h"

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "pmf/geometry/camera.h"

namespace pmf::social {
namespace {

using core::KeypointId;

struct ArmIds {
  KeypointId shoulder, elbow, wrist;
};
constexpr ArmIds kArms[] = {
    {KeypointId::kLeftShoulder, KeypointId::kLeftElbow, KeypointId::kLeftWrist},
    {KeypointId::kRightShoulder, KeypointId::kRightElbow, KeypointId::kRightWrist}};

// The wrist's sideways offset from the elbow in forearm lengths, when the
// wrist is above the shoulder; nullopt when it is not (or not seen).
std::optional<double> RaisedSwing(const core::Person& body, const ArmIds& arm, float min_score) {
  const core::Keypoint& shoulder = body.at(arm.shoulder);
  const core::Keypoint& elbow = body.at(arm.elbow);
  const core::Keypoint& wrist = body.at(arm.wrist);
  if (shoulder.score <= min_score || elbow.score <= min_score || wrist.score <= min_score) {
    return std::nullopt;
  }
  const double forearm = std::hypot(wrist.x - elbow.x, wrist.y - elbow.y);
  if (!(forearm > 0.0) || wrist.y >= shoulder.y) return std::nullopt;
  return (wrist.x - elbow.x) / forearm;
}

// Turning points of `swing` that are at least `min_swing` from the previous one.
int Reversals(const std::vector<double>& swing, double min_swing) {
  if (swing.size() < 3) return 0;
  int reversals = 0;
  double extreme = swing.front();
  int direction = 0;  // +1 rising, -1 falling, 0 not yet known
  for (std::size_t i = 1; i < swing.size(); ++i) {
    const double delta = swing[i] - extreme;
    if (direction >= 0 && delta > 0) {
      extreme = swing[i];
      direction = 1;
    } else if (direction <= 0 && delta < 0) {
      extreme = swing[i];
      direction = -1;
    } else if (std::abs(delta) >= min_swing) {  // turned back far enough
      ++reversals;
      extreme = swing[i];
      direction = -direction;
    }
  }
  return reversals;
}

bool ArmWaves(std::span<const ArmFrame> frames, std::size_t arm_index, const WavingConfig& config) {
  int calling = 0;
  int raised = 0;
  std::vector<double> swing;
  for (const ArmFrame& frame : frames) {
    const geometry::Gesture gesture =
        arm_index == 0 ? frame.gestures.left_arm : frame.gestures.right_arm;
    if (gesture == geometry::Gesture::kCall) ++calling;
    if (const auto s = RaisedSwing(frame.body, kArms[arm_index], config.min_keypoint_score)) {
      ++raised;
      swing.push_back(*s);
    }
  }
  const double n = static_cast<double>(frames.size());
  // Fewer frames than a second of them: a single raised hand, not a wave.
  if (frames.back().t_ms - frames.front().t_ms < config.min_span_ms) return false;
  if (calling >= config.sustained_share * n) return true;
  return raised >= config.raised_share * n &&
         Reversals(swing, config.min_swing) >= config.min_reversals;
}

}  // namespace

core::Status EngagementConfig::Validate() const {
  if (!(near_m > 0.0 && far_m > near_m && std::isfinite(far_m))) {
    return absl::InvalidArgumentError("engagement near_m and far_m must satisfy 0 < near < far");
  }
  if (!(half_angle_deg > 0.0 && half_angle_deg <= 90.0)) {
    return absl::InvalidArgumentError("engagement half_angle_deg must be in (0, 90]");
  }
  if (!(hysteresis_m >= 0.0 && hysteresis_deg >= 0.0 && hysteresis_m < near_m)) {
    return absl::InvalidArgumentError("engagement hysteresis must be >= 0 and below near_m");
  }
  return absl::OkStatus();
}

core::Status WavingConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("waving min_keypoint_score must be in [0, 1)");
  }
  if (window_ms <= 0 || min_span_ms < 0 || min_span_ms > window_ms) {
    return absl::InvalidArgumentError("waving window_ms must be > 0 and >= min_span_ms >= 0");
  }
  if (!(sustained_share > 0.0 && sustained_share <= 1.0 && raised_share > 0.0 &&
        raised_share <= 1.0 && min_reversals >= 1 && min_swing > 0.0)) {
    return absl::InvalidArgumentError(
        "waving shares must be in (0, 1], min_reversals >= 1, min_swing > 0");
  }
  return absl::OkStatus();
}

int EngagementZone(double distance_m, double bearing_rad, int previous,
                   const EngagementConfig& config) {
  const double off_axis_deg = std::abs(bearing_rad) * 180.0 / std::numbers::pi;
  // A boundary moves outward for the zone inside it, so staying in is easier
  // than getting in; a person not placed before meets the boundary itself.
  auto inside = [&](int zone, double limit_m) {
    const double side = previous == 0 ? 0.0 : (previous <= zone ? 1.0 : -1.0);
    return distance_m < limit_m + side * config.hysteresis_m &&
           off_axis_deg <= config.half_angle_deg + side * config.hysteresis_deg;
  };
  if (inside(1, config.near_m)) return 1;
  if (inside(2, config.far_m)) return 2;
  return 3;
}

bool IsWaving(std::span<const ArmFrame> frames, const WavingConfig& config) {
  if (frames.empty()) return false;
  const std::int64_t since = frames.back().t_ms - config.window_ms;
  std::size_t first = 0;
  while (first < frames.size() && frames[first].t_ms < since) ++first;
  const auto window = frames.subspan(first);
  return ArmWaves(window, 0, config) || ArmWaves(window, 1, config);
}

}  // namespace pmf::social
