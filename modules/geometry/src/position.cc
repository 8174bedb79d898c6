#include "pmf/geometry/position.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "absl/strings/str_cat.h"
#include "pmf/geometry/distance_fusion.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
constexpr double kPi = std::numbers::pi;

// [px] Measured length of every limb; nullopt = an end not visible or too short.
using LimbLengths = std::array<std::optional<double>, kNumLimbs>;

// Visible with finite coordinates.
bool Usable(const core::Keypoint& keypoint, float min_score) {
  return keypoint.score > min_score && std::isfinite(keypoint.x) && std::isfinite(keypoint.y);
}

// [px] Image x of the point whose bearing is the person's: the neck (eq. 1),
// else the hips' midpoint, else the mean of the visible keypoints.
std::optional<double> AnchorX(const core::Person& person, float min_score) {
  const core::Keypoint& neck = person.at(KeypointId::kNeck);
  const core::Keypoint& left_hip = person.at(KeypointId::kLeftHip);
  const core::Keypoint& right_hip = person.at(KeypointId::kRightHip);
  if (Usable(neck, min_score)) return neck.x;
  if (Usable(left_hip, min_score) && Usable(right_hip, min_score)) {
    return 0.5 * (left_hip.x + right_hip.x);
  }
  double sum = 0.0;
  int count = 0;
  for (const core::Keypoint& keypoint : person.keypoints) {
    if (Usable(keypoint, min_score)) {
      sum += keypoint.x;
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

// The keypoints as the camera would see them turned by `bearing_rad` about
// its vertical axis (the optical centre fixed), so that the person is on the
// new optical axis: every pixel's ray (1, (cx - u)/f, (cy - v)/f) is rotated
// by -bearing and re-projected. The calibration pose (on the axis, facing the
// camera) is then reproduced exactly: in the raw image, a segment across the
// line of sight at bearing phi is magnified by 1/cos(phi) (+10% at 25 deg), so
// an off-axis person's shoulders would beat every other limb's ratio and the
// distance would come out that much short. The neck is derived again from the
// turned shoulders, as the pose stage derives it from the raw ones.
core::Person TurnedTowards(const core::Person& person, const CameraModel& camera,
                           double bearing_rad) {
  const double f = camera.FocalLengthPx();
  const double cx = camera.CentreXPx();
  const double cy = camera.CentreYPx();
  const double c = std::cos(bearing_rad);
  const double s = std::sin(bearing_rad);
  core::Person turned = person;
  for (core::Keypoint& keypoint : turned.keypoints) {
    const double ray_left = (cx - keypoint.x) / f;  // ray: 1 forward, ray_left, up
    const double forward = c + s * ray_left;        // rotated by -bearing about the vertical
    const double new_left = c * ray_left - s;
    if (!(forward > 0.0)) {
      keypoint.score = 0.0f;
      continue;
    }
    keypoint.x = static_cast<float>(cx - f * new_left / forward);
    keypoint.y = static_cast<float>(cy + (keypoint.y - cy) / forward);
  }
  const core::Keypoint& left = turned.at(KeypointId::kLeftShoulder);
  const core::Keypoint& right = turned.at(KeypointId::kRightShoulder);
  core::Keypoint& neck = turned.at(KeypointId::kNeck);
  if (neck.score > 0.0f && left.score > 0.0f && right.score > 0.0f) {
    neck.x = 0.5f * (left.x + right.x);
    neck.y = 0.5f * (left.y + right.y);
  }
  return turned;
}

// [rad] Bearing of the person's anchor point (AnchorX). The 2D mid-shoulder
// neck of someone facing the camera off-axis is not the image of their 3D
// mid-shoulder point (the shoulders are at different depths; 0.75 deg off at
// 1 m and 15 deg), so the bearing is refined in the turned view, where the
// shoulders are at equal depth. Two refinements bring it below 0.01 deg.
std::optional<double> PersonBearing(const core::Person& person, const CameraModel& camera,
                                    float min_score) {
  const std::optional<double> anchor_x = AnchorX(person, min_score);
  if (!anchor_x) return std::nullopt;
  double bearing = camera.BearingRad(*anchor_x);
  constexpr int kRefinements = 2;
  for (int i = 0; i < kRefinements; ++i) {
    const std::optional<double> turned_x =
        AnchorX(TurnedTowards(person, camera, bearing), min_score);
    if (!turned_x) break;
    bearing += camera.BearingRad(*turned_x);
  }
  return bearing;
}

LimbLengths MeasureLimbs(const core::Person& person, const PositionConfig& config) {
  LimbLengths lengths;
  for (Limb limb : AllLimbs()) {
    const std::optional<float> length = LimbLength(person, limb, config.min_keypoint_score);
    if (length && std::isfinite(*length) && *length >= config.min_limb_length_px) {
      lengths[static_cast<std::size_t>(limb)] = *length;
    }
  }
  return lengths;
}

// Reference limb candidates, tried in order: the first tier with a measured,
// calibrated limb gives the reference.
enum class Tier { kBody, kArms, kNeckToNose, kFace };

Tier TierOf(Limb limb, const PositionConfig& config) {
  if (IsFaceLimb(limb)) return Tier::kFace;
  const bool arm = limb == Limb::kLeftArm || limb == Limb::kRightArm ||
                   limb == Limb::kLeftForearm || limb == Limb::kRightForearm;
  if (arm && !config.arms_with_body_limbs) return Tier::kArms;
  if (limb == Limb::kNeckToNose && !config.neck_to_nose_with_body_limbs) return Tier::kNeckToNose;
  return Tier::kBody;
}

struct Candidate {
  Limb limb;
  double ratio;  // measured / calibrated length at the reference distance
};

// The measured, calibrated limbs of `tier` with their ratios.
std::vector<Candidate> Candidates(const LimbLengths& lengths, const CalibrationProfile& profile,
                                  const PositionConfig& config, Tier tier) {
  std::vector<Candidate> candidates;
  for (Limb limb : AllLimbs()) {
    const std::optional<double>& measured = lengths[static_cast<std::size_t>(limb)];
    if (TierOf(limb, config) != tier || !measured) continue;
    const std::optional<double> calibrated =
        profile.ExpectedLengthPx(limb, config.reference_distance_m);
    if (calibrated) candidates.push_back({limb, *measured / *calibrated});
  }
  return candidates;
}

struct Reference {
  Limb limb;                // the largest ratio: the least foreshortened limb
  std::vector<Limb> peers;  // the limbs whose distances are combined, limb included
};

// The first tier with a candidate gives the reference limb: the largest ratio
// (paper 001 section 3.1), plus the limbs within the agreement band of it.
std::optional<Reference> ChooseReference(const LimbLengths& lengths,
                                         const CalibrationProfile& profile,
                                         const PositionConfig& config) {
  for (Tier tier : {Tier::kBody, Tier::kArms, Tier::kNeckToNose, Tier::kFace}) {
    const std::vector<Candidate> candidates = Candidates(lengths, profile, config, tier);
    if (candidates.empty()) continue;
    const Candidate best =
        *std::max_element(candidates.begin(), candidates.end(),
                          [](const Candidate& a, const Candidate& b) { return a.ratio < b.ratio; });
    Reference reference{best.limb, {}};
    for (const Candidate& candidate : candidates) {
      if (candidate.ratio >= best.ratio * (1.0 - config.agreement_band)) {
        reference.peers.push_back(candidate.limb);
      }
    }
    return reference;
  }
  return std::nullopt;
}

// [m] Median of the peers' distances; nullopt if none gives one.
std::optional<double> ReferenceDistance(const Reference& reference, const LimbLengths& lengths,
                                        const CalibrationProfile& profile,
                                        const PositionConfig& config) {
  std::vector<double> distances;
  for (Limb limb : reference.peers) {
    const std::optional<double> d = profile.DistanceForLength(
        limb, *lengths[static_cast<std::size_t>(limb)], config.interpolation);
    if (d && std::isfinite(*d) && *d > 0.0) distances.push_back(*d);
  }
  if (distances.empty()) return std::nullopt;
  std::sort(distances.begin(), distances.end());
  const std::size_t n = distances.size();
  return n % 2 == 1 ? distances[n / 2] : 0.5 * (distances[n / 2 - 1] + distances[n / 2]);
}

double VisibleScore(const core::Person& person, KeypointId id, float min_score) {
  return Visible(person, id, min_score) ? person.at(id).score : 0.0;
}

// Fuses the ground contact distance into `position` (limb distance set),
// when an ankle is in view and the two agree within the gate.
void FuseGroundContact(const core::Person& raw_person, const CameraModel& pitched_camera,
                       const PositionConfig& config, Position& position) {
  const std::optional<GroundContact> contact =
      EstimateGroundContact(raw_person, pitched_camera, config.GroundContactParameters());
  if (!contact) return;
  position.ground_contact_distance = contact->distance_m;
  const std::optional<DistanceEstimate> fused =
      FuseDistances({position.distance, position.distance_sd}, {contact->distance_m, contact->sd_m},
                    config.fusion_gate_sd);
  if (!fused) return;
  position.distance = fused->distance_m;
  position.distance_sd = fused->sd_m;
  position.distance_source = DistanceSource::kLimbsAndGroundContact;
}

}  // namespace

core::Status PositionConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position min_keypoint_score must be in [0, 1), got ", min_keypoint_score));
  }
  if (!std::isfinite(reference_distance_m) || reference_distance_m <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("position reference_distance_m must be positive, got ", reference_distance_m));
  }
  if (interpolation != DistanceInterpolation::kInverseLength &&
      interpolation != DistanceInterpolation::kLength) {
    return absl::InvalidArgumentError("position interpolation must be inverse_length or length");
  }
  if (!(agreement_band >= 0.0 && agreement_band < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position agreement_band must be in [0, 1), got ", agreement_band));
  }
  if (!std::isfinite(min_limb_length_px) || min_limb_length_px < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("position min_limb_length_px must be >= 0, got ", min_limb_length_px));
  }
  if (!(ground_contact_min_score >= 0.0f && ground_contact_min_score < 1.0f)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "position ground_contact_min_score must be in [0, 1), got ", ground_contact_min_score));
  }
  if (!(std::isfinite(ankle_row_sd_px) && ankle_row_sd_px > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position ankle_row_sd_px must be > 0, got ", ankle_row_sd_px));
  }
  if (!(pitch_sd_deg > 0.0 && pitch_sd_deg < 45.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position pitch_sd_deg must be in (0, 45), got ", pitch_sd_deg));
  }
  if (!(limb_distance_sd > 0.0 && limb_distance_sd < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position limb_distance_sd must be in (0, 1), got ", limb_distance_sd));
  }
  if (!(std::isfinite(fusion_gate_sd) && fusion_gate_sd > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position fusion_gate_sd must be > 0, got ", fusion_gate_sd));
  }
  return absl::OkStatus();
}

GroundContactParams PositionConfig::GroundContactParameters() const {
  return {.min_ankle_score = ground_contact_min_score,
          .ankle_row_sd_px_at_640 = ankle_row_sd_px,
          .pitch_sd_rad = DegToRad(pitch_sd_deg)};
}

double NormalizeAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double SideBalance(const core::Person& person, float min_score) {
  const double right = VisibleScore(person, KeypointId::kRightEye, min_score) +
                       VisibleScore(person, KeypointId::kRightEar, min_score) +
                       VisibleScore(person, KeypointId::kRightShoulder, min_score);
  const double left = VisibleScore(person, KeypointId::kLeftEye, min_score) +
                      VisibleScore(person, KeypointId::kLeftEar, min_score) +
                      VisibleScore(person, KeypointId::kLeftShoulder, min_score);
  if (right + left <= 0.0) return 0.0;
  return (right - left) / (right + left);
}

bool FacesCamera(const core::Person& person, float min_score) {
  // Facing the camera, the person's right side is on the image left.
  if (Visible(person, KeypointId::kRightShoulder, min_score) &&
      Visible(person, KeypointId::kLeftShoulder, min_score)) {
    return person.at(KeypointId::kRightShoulder).x < person.at(KeypointId::kLeftShoulder).x;
  }
  return Visible(person, KeypointId::kNose, min_score);
}

// Signs of eq. 2, from the frame (theta CCW, pi = facing the robot), relative
// to the line of sight (bearing 0):
// - Facing the camera, theta = pi. Turning CCW by d (seen from above) gives
//   theta = pi + d, forward = (-cos d, -sin d), left = (sin d, -cos d): the
//   left side turns away (+x), the right side toward the camera, so psi > 0.
//   theta grows with psi: alpha = +pi/2, beta = pi; psi = 1 (right profile)
//   gives 3pi/2 = -pi/2, facing the robot's right.
// - Back to the camera, theta = 0. Turning CCW by d gives forward = (cos d,
//   sin d), left = (-sin d, cos d): the left side turns toward the camera,
//   psi < 0 while theta grows: alpha = -pi/2, beta = 0; psi = 1 again gives
//   -pi/2, so both halves agree at the profile views.
// The keypoints show the orientation relative to the line of sight; a person
// at bearing phi facing the camera faces direction pi + phi in the map frame.
double OrientationRad(const core::Person& person, double bearing_rad, float min_score) {
  const double psi = SideBalance(person, min_score);
  const bool front = FacesCamera(person, min_score);
  const double alpha = front ? kPi / 2.0 : -kPi / 2.0;
  const double beta = front ? kPi : 0.0;
  return NormalizeAngle(alpha * psi + beta + bearing_rad);
}

std::optional<Position> EstimatePosition(const core::Person& raw_person,
                                         const CalibrationProfile& profile,
                                         const CameraModel& pitched_camera,
                                         const PositionConfig& config) {
  if (!pitched_camera.Validate().ok() || !config.Validate().ok()) return std::nullopt;
  const CameraModel camera = LevelCamera(pitched_camera);
  const core::Person person = Levelled(raw_person, pitched_camera);
  const bool same_camera =
      profile.image_width() == camera.image_width &&
      std::abs(profile.horizontal_fov_rad() - camera.horizontal_fov_rad) < 1e-9;
  const CalibrationProfile scaled =
      same_camera ? CalibrationProfile() : ScaleProfile(profile, camera);
  const CalibrationProfile& calibration = same_camera ? profile : scaled;

  const std::optional<double> bearing_or = PersonBearing(person, camera, config.min_keypoint_score);
  if (!bearing_or || !std::isfinite(*bearing_or)) return std::nullopt;
  const double bearing = *bearing_or;
  const LimbLengths lengths = MeasureLimbs(TurnedTowards(person, camera, bearing), config);
  const std::optional<Reference> reference = ChooseReference(lengths, calibration, config);
  if (!reference) return std::nullopt;
  // The profile's distances are along the line of sight of a person on the
  // axis; in the turned view that is the distance D along the ground.
  const std::optional<double> distance =
      ReferenceDistance(*reference, lengths, calibration, config);
  if (!distance) return std::nullopt;

  Position position;
  position.reference_limb = reference->limb;
  position.limb_distance = *distance;
  position.distance = *distance;
  position.distance_sd = config.limb_distance_sd * *distance;
  if (config.ground_contact) {
    FuseGroundContact(raw_person, pitched_camera, config, position);
  }
  // x = Z = D cos(phi) is the depth along the level camera's axis and
  // y = Z (cx - u) / f = D sin(phi): paper 001 eq. 1 with the exact bearing.
  position.x = position.distance * std::cos(bearing);
  position.y = position.distance * std::sin(bearing);
  position.bearing = bearing;
  position.theta = OrientationRad(person, position.bearing, config.min_keypoint_score);
  if (!std::isfinite(position.distance) || !std::isfinite(position.theta)) return std::nullopt;
  return position;
}

}  // namespace pmf::geometry
