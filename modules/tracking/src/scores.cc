#include "scores.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace pmf::tracking {
namespace internal {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

double RegionColorScore(const color::Lab& observed, const color::Lab& tracked, double scale_de) {
  return std::exp(-static_cast<double>(color::DeltaE2000(observed, tracked)) / scale_de);
}

// A lower bound of DeltaE2000(x, y) from lightness alone. CIEDE2000 is
// sqrt(dL^2 + dC^2 + dH^2 + R_T dC dH) with dL = |L1 - L2| / S_L and
// |R_T| <= 2, so the chroma-hue part is >= (|dC| - |dH|)^2 >= 0 and the
// distance >= dL. S_L as in Sharma et al. (2005) eq. 18.
double DeltaE2000LowerBound(const color::Lab& x, const color::Lab& y) {
  const double mean_l = (static_cast<double>(x.l) + y.l) / 2.0;
  const double l50 = (mean_l - 50.0) * (mean_l - 50.0);
  const double s_l = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
  // Shrunk by 1e-5 so that DeltaE2000's float rounding cannot beat it.
  return std::fabs(static_cast<double>(x.l) - y.l) / s_l * (1.0 - 1e-5);
}

}  // namespace

std::optional<color::Lab> MeanLab(std::span<const color::Hsv> colors) {
  if (colors.empty()) return std::nullopt;
  return color::RgbToLab(color::HsvToRgb(MeanColor(colors)));
}

TrackCues MakeTrackCues(const Track& track, std::int64_t now_ms, const TrackerConfig& config,
                        bool with_colors) {
  TrackCues cues;
  cues.faces = &track.faces;
  for (const auto& [label, face] : track.faces) cues.face_total += face.weight;
  if (with_colors) {
    cues.shirt = MeanLab(track.shirt_colors);
    cues.trousers = MeanLab(track.trousers_colors);
  }
  if (!track.has_position) return cues;
  const double dt_s = std::max<std::int64_t>(0, now_ms - track.last_seen_ms) / 1000.0;
  if (dt_s > config.low_rate_dt_s) {
    cues.motion = TrackCues::Motion::kGate;
    cues.last = track.state.head<2>();
    cues.gate_m = config.v_max_mps * dt_s;
    return cues;
  }
  // Predicted on a copy: the paper keeps the filter state only on the track
  // that takes the observation, and Update corrects that one itself.
  StateVector state = track.state;
  StateCovariance covariance = track.covariance;
  Predict(dt_s, config.process_noise_accel, &state, &covariance);
  cues.motion = TrackCues::Motion::kKalman;
  cues.expected = Expect(state, covariance, config.measurement_noise_m);
  return cues;
}

ObservationCues MakeObservationCues(const Observation& observation) {
  ObservationCues cues;
  if (observation.face_label) cues.face_label = *observation.face_label;
  if (observation.shirt_rgb) cues.shirt = color::RgbToLab(*observation.shirt_rgb);
  if (observation.trousers_rgb) cues.trousers = color::RgbToLab(*observation.trousers_rgb);
  if (observation.position) cues.position = *observation.position;
  return cues;
}

std::optional<double> FaceScore(const ObservationCues& o, const TrackCues& t) {
  if (o.face_label.empty() || t.faces == nullptr || !(t.face_total > 0.0)) return std::nullopt;
  const auto it = t.faces->find(o.face_label);
  return it == t.faces->end() ? 0.0 : it->second.weight / t.face_total;
}

std::optional<double> ColorScore(const ObservationCues& o, const TrackCues& t, double scale_de) {
  double sum = 0.0;
  int regions = 0;
  if (o.shirt && t.shirt) {
    sum += RegionColorScore(*o.shirt, *t.shirt, scale_de);
    ++regions;
  }
  if (o.trousers && t.trousers) {
    sum += RegionColorScore(*o.trousers, *t.trousers, scale_de);
    ++regions;
  }
  if (regions == 0) return std::nullopt;
  return sum / regions;
}

std::optional<double> PoseScore(const ObservationCues& o, const TrackCues& t) {
  if (!o.position) return std::nullopt;
  switch (t.motion) {
    case TrackCues::Motion::kNone:
      return std::nullopt;
    case TrackCues::Motion::kKalman:
      return std::exp(-0.5 * MahalanobisSquared(t.expected, *o.position));
    case TrackCues::Motion::kGate:
      // Eq. 5 as an absolute 0/1, not normalised over the tracks as in the
      // paper: normalised, a lone track far beyond the gate would still
      // score 1 for lack of competitors, and a pair's score would depend on
      // which other people happen to be tracked.
      return (*o.position - t.last).norm() <= t.gate_m ? 1.0 : 0.0;
  }
  return std::nullopt;
}

double CombineScores(const std::optional<double>& face, const std::optional<double>& color,
                     const std::optional<double>& pose, const TrackerConfig& config) {
  double sum = 0.0, weights = 0.0;
  if (face) {
    sum += config.face_weight * *face;
    weights += config.face_weight;
  }
  if (color) {
    sum += config.color_weight * *color;
    weights += config.color_weight;
  }
  if (pose) {
    sum += config.pose_weight * *pose;
    weights += config.pose_weight;
  }
  return weights > 0.0 ? sum / weights : 0.0;
}

Scores ScorePair(const ObservationCues& o, const TrackCues& t, const TrackerConfig& config) {
  Scores scores;
  scores.face = FaceScore(o, t);
  scores.color = ColorScore(o, t, config.color_scale_de);
  scores.pose = PoseScore(o, t);
  scores.general = CombineScores(scores.face, scores.color, scores.pose, config);
  return scores;
}

double AssociationScore(const ObservationCues& o, const TrackCues& t, const TrackerConfig& config,
                        double threshold) {
  const std::optional<double> face = FaceScore(o, t);
  const std::optional<double> pose = PoseScore(o, t);
  const bool shirt = o.shirt && t.shirt;
  const bool trousers = o.trousers && t.trousers;
  if (shirt || trousers) {
    // Upper bounds of the colour score: 1, then from lightness alone.
    const double scale = config.color_scale_de;
    double bound = 1.0;
    // The margin keeps rounding in CombineScores from deciding a tie.
    const double margin = 1e-9;
    if (CombineScores(face, bound, pose, config) < threshold - margin) {
      return -std::numeric_limits<double>::infinity();
    }
    bound = ((shirt ? std::exp(-DeltaE2000LowerBound(*o.shirt, *t.shirt) / scale) : 0.0) +
             (trousers ? std::exp(-DeltaE2000LowerBound(*o.trousers, *t.trousers) / scale) : 0.0)) /
            ((shirt ? 1 : 0) + (trousers ? 1 : 0));
    if (CombineScores(face, bound, pose, config) < threshold - margin) {
      return -std::numeric_limits<double>::infinity();
    }
  }
  return CombineScores(face, ColorScore(o, t, config.color_scale_de), pose, config);
}

}  // namespace internal

double ForgetScore(const ForgetConfig& config, double weight, double elapsed_s) {
  // Eq. 4. weight >= Th_w: the argument falls 1 per second from Th_t;
  // weight w < Th_w: Th_w / w times as fast, so a one-off sighting goes
  // Th_w times sooner.
  if (!(weight > 0.0)) return -std::numeric_limits<double>::infinity();
  const double argument = config.th_t_s - config.th_w / std::min(config.th_w, weight) * elapsed_s;
  if (!(argument > 0.0)) return -std::numeric_limits<double>::infinity();
  return 1.0 + std::log(argument);
}

color::Hsv MeanColor(std::span<const color::Hsv> colors) {
  color::Hsv mean;
  if (colors.empty()) return mean;
  // Hue is an angle: the mean of 350 and 10 deg is 0, not 180 (the original
  // code averaged the numbers). Each hue is a unit vector weighted by its
  // saturation, since the hue of a near-gray is noise.
  double x = 0.0, y = 0.0, saturation = 0.0, value = 0.0;
  for (const color::Hsv& c : colors) {
    x += c.saturation * std::cos(c.hue_deg * internal::kRadPerDeg);
    y += c.saturation * std::sin(c.hue_deg * internal::kRadPerDeg);
    saturation += c.saturation;
    value += c.value;
  }
  const double n = static_cast<double>(colors.size());
  // Opposite hues of equal weight, or all grays: no mean hue.
  if (std::hypot(x, y) > 1e-6 * n) {
    double hue = std::atan2(y, x) / internal::kRadPerDeg;
    if (hue < 0.0) hue += 360.0;
    mean.hue_deg = static_cast<float>(hue);
    if (mean.hue_deg >= 360.0f) mean.hue_deg = 0.0f;  // -1e-15 + 360 rounds to 360
  }
  mean.saturation = static_cast<float>(saturation / n);
  mean.value = static_cast<float>(value / n);
  return mean;
}

}  // namespace pmf::tracking
