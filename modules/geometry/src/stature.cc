#include "pmf/geometry/stature.h"

#include <cmath>
#include <initializer_list>

#include "absl/strings/str_cat.h"
#include "pmf/geometry/default_profile.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;

// Height above the floor of a keypoint of the average adult, as a share of
// stature.
double ShareOfStature(KeypointId id) {
  return AverageAdultKeypoints()[static_cast<std::size_t>(id)].up / kAverageAdultStatureM;
}

// The mean image row of the visible ones of a left/right pair, and its share
// of stature; nullopt when neither is seen.
struct Level {
  double row_px = 0.0;
  double share = 0.0;
};

std::optional<Level> PairLevel(const core::Person& person, KeypointId left, KeypointId right,
                               float min_score) {
  double sum = 0.0;
  int seen = 0;
  for (const KeypointId id : {left, right}) {
    const core::Keypoint& k = person.at(id);
    if (k.score > min_score) {
      sum += k.y;
      ++seen;
    }
  }
  if (seen == 0) return std::nullopt;
  return Level{sum / seen, ShareOfStature(left)};
}

// The highest body level a standing person shows: eyes, else nose, else
// ears, else shoulders (a tall person near a level camera: the head above
// the image).
std::optional<Level> HighLevel(const core::Person& person, float min_score) {
  if (auto eyes = PairLevel(person, KeypointId::kLeftEye, KeypointId::kRightEye, min_score)) {
    return eyes;
  }
  const core::Keypoint& nose = person.at(KeypointId::kNose);
  if (nose.score > min_score) return Level{nose.y, ShareOfStature(KeypointId::kNose)};
  if (auto ears = PairLevel(person, KeypointId::kLeftEar, KeypointId::kRightEar, min_score)) {
    return ears;
  }
  return PairLevel(person, KeypointId::kLeftShoulder, KeypointId::kRightShoulder, min_score);
}

// H from a low and a high level at one depth (the header's formula).
std::optional<double> FromTwoLevels(const Level& low, const Level& high,
                                    const CameraModel& camera) {
  const double cy = camera.CentreYPx();
  const double below = low.row_px - cy;   // a
  const double above = cy - high.row_px;  // e
  if (below <= 0.0 || below + above <= 0.0 || high.share <= low.share) return std::nullopt;
  const double denominator = low.share + below * (high.share - low.share) / (below + above);
  if (denominator <= 0.0) return std::nullopt;
  return camera.height_m / denominator;
}

}  // namespace

core::Status StatureConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("stature.min_keypoint_score must be in [0, 1)");
  }
  if (!(min_stature_m > 0.0 && max_stature_m > min_stature_m && std::isfinite(max_stature_m))) {
    return absl::InvalidArgumentError(absl::StrCat(
        "stature range [", min_stature_m, ", ", max_stature_m, "] m must be positive and ordered"));
  }
  return absl::OkStatus();
}

std::optional<StatureEstimate> EstimateStature(const core::Person& raw_person,
                                               const CameraModel& pitched_camera, Posture posture,
                                               const std::optional<Position>& position,
                                               const StatureConfig& config) {
  if (!pitched_camera.Validate().ok() || pitched_camera.height_m <= 0.0) return std::nullopt;
  // The rows below are those of a level camera (camera.h).
  const CameraModel camera = LevelCamera(pitched_camera);
  const core::Person person = Levelled(raw_person, pitched_camera);
  if (posture != Posture::kStanding && posture != Posture::kSitting) return std::nullopt;
  const float min_score = config.min_keypoint_score;
  const std::optional<Level> feet =
      PairLevel(person, KeypointId::kLeftAnkle, KeypointId::kRightAnkle, min_score);
  const std::optional<Level> high =
      posture == Posture::kStanding
          ? HighLevel(person, min_score)
          : PairLevel(person, KeypointId::kLeftKnee, KeypointId::kRightKnee, min_score);
  if (!high) return std::nullopt;

  std::optional<StatureEstimate> estimate;
  if (feet) {
    if (const auto stature = FromTwoLevels(*feet, *high, camera)) {
      estimate = StatureEstimate{*stature, StatureMethod::kGroundContact};
    }
  } else if (posture == Posture::kStanding && position && position->x > 0.0) {
    const double above_camera_m =
        (camera.CentreYPx() - high->row_px) * position->x / camera.FocalLengthPx();
    estimate = StatureEstimate{(camera.height_m + above_camera_m) / high->share,
                               StatureMethod::kHeadAtDistance};
  }
  if (!estimate || !(estimate->stature_m >= config.min_stature_m &&
                     estimate->stature_m <= config.max_stature_m)) {
    return std::nullopt;
  }
  return estimate;
}

}  // namespace pmf::geometry
