#include "pmf/geometry/floor_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pmf::geometry {
namespace {

// [deg] The pitch search: Pepper's head pitches between about -40 and +36 deg,
// but a calibration photo with the whole body in view and the head near level
// is within +-30; 0.01 deg is 0.1 px at 640 px.
constexpr double kMaxPitchDeg = 30.0;
constexpr double kPitchStepDeg = 0.01;

struct Row {
  double distance_m;
  core::Person person;
};

// log g_i(p): the ground contact at unit height above the ankle, or nullopt.
std::optional<double> LogUnitContact(const core::Person& person, CameraModel camera,
                                     double pitch_rad, const GroundContactParams& params) {
  camera.pitch_rad = pitch_rad;
  // Unit height above the ankle: (h - Y_a) = 1.
  camera.height_m = 1.0 + kAnkleHeightM;
  const std::optional<GroundContact> contact = EstimateGroundContact(person, camera, params);
  if (!contact) return std::nullopt;
  return std::log(contact->distance_m);
}

struct Candidate {
  double log_height_above_ankle;
  double sum_squares;
};

// For one pitch: the best log(h - Y_a) (fitted or given) and the squared error.
std::optional<Candidate> AtPitch(const std::vector<Row>& rows, const CameraModel& camera,
                                 double pitch_rad, bool fit_height,
                                 const GroundContactParams& params) {
  std::vector<double> residuals;  // log D_i - log g_i(p)
  for (const Row& row : rows) {
    const std::optional<double> log_g = LogUnitContact(row.person, camera, pitch_rad, params);
    if (!log_g) return std::nullopt;  // an ankle above the horizon at this pitch
    residuals.push_back(std::log(row.distance_m) - *log_g);
  }
  double log_h = std::log(camera.height_m - kAnkleHeightM);
  if (fit_height) {
    log_h = 0.0;
    for (double r : residuals) log_h += r;
    log_h /= static_cast<double>(residuals.size());
  }
  double sum = 0.0;
  for (double r : residuals) sum += (r - log_h) * (r - log_h);
  return Candidate{log_h, sum};
}

}  // namespace

std::optional<FloorFit> FitFloor(std::span<const FloorPhoto> photos, const CameraModel& camera,
                                 const GroundContactParams& params) {
  if (!camera.Validate().ok() || !(camera.height_m > kAnkleHeightM)) return std::nullopt;
  std::vector<Row> rows;
  double nearest = std::numeric_limits<double>::infinity();
  double farthest = 0.0;
  for (const FloorPhoto& photo : photos) {
    if (!(photo.distance_m > 0.0) || !std::isfinite(photo.distance_m)) continue;
    // An ankle in the image; whether it is below the horizon depends on the
    // pitch, which the search decides.
    bool any_ankle = false;
    for (core::KeypointId id : {core::KeypointId::kLeftAnkle, core::KeypointId::kRightAnkle}) {
      const core::Keypoint& k = photo.person.at(id);
      any_ankle = any_ankle || (k.score > params.min_ankle_score && std::isfinite(k.y) &&
                                k.y >= 0.0f && k.y <= static_cast<float>(camera.image_height));
    }
    if (!any_ankle) continue;
    rows.push_back({photo.distance_m, photo.person});
    nearest = std::min(nearest, photo.distance_m);
    farthest = std::max(farthest, photo.distance_m);
  }
  if (rows.empty()) return std::nullopt;
  const bool fit_height = static_cast<int>(rows.size()) >= kMinPhotosForHeight &&
                          farthest >= kMinDistanceRatioForHeight * nearest;
  std::optional<Candidate> best;
  double best_pitch = 0.0;
  const int steps = static_cast<int>(std::lround(kMaxPitchDeg / kPitchStepDeg));
  for (int i = -steps; i <= steps; ++i) {
    const double pitch = DegToRad(i * kPitchStepDeg);
    const std::optional<Candidate> candidate = AtPitch(rows, camera, pitch, fit_height, params);
    if (candidate && (!best || candidate->sum_squares < best->sum_squares)) {
      best = candidate;
      best_pitch = pitch;
    }
  }
  if (!best) return std::nullopt;
  FloorFit fit;
  fit.height_m = std::exp(best->log_height_above_ankle) + kAnkleHeightM;
  fit.pitch_rad = best_pitch;
  fit.height_fitted = fit_height;
  fit.photos = static_cast<int>(rows.size());
  fit.rms_log_error = std::sqrt(best->sum_squares / static_cast<double>(rows.size()));
  return fit;
}

}  // namespace pmf::geometry
