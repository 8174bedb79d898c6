// The cues of general_score (paper 001 eq. 3) between an observation and a
// track, split so that Update computes each side's part once per frame and
// only the cheap pairwise part per (observation, track) pair.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "kalman.h"
#include "pmf/color/color_space.h"
#include "pmf/tracking/tracker.h"

namespace pmf::tracking::internal {

// What scoring needs of a track at one instant.
struct TrackCues {
  const std::map<std::string, FaceLabel, std::less<>>* faces = nullptr;
  double face_total = 0.0;  // [observations] sum of the label weights
  // CIELAB of the mean colour of each FIFO; nullopt for an empty FIFO.
  std::optional<color::Lab> shirt, trousers;
  enum class Motion {
    kNone,    // no position yet
    kKalman,  // filter predicted to now
    kGate,    // eq. 5: last position and a v_max * dt radius
  } motion = Motion::kNone;
  ExpectedPosition expected;         // kKalman
  Position last = Position::Zero();  // kGate [m]
  double gate_m = 0.0;               // kGate [m]
};

struct ObservationCues {
  std::string_view face_label;  // empty: no identified face
  std::optional<color::Lab> shirt, trousers;
  std::optional<Position> position;  // [m]
};

// `with_colors` false leaves shirt and trousers unset, for a caller that
// keeps the mean colours itself.
TrackCues MakeTrackCues(const Track& track, std::int64_t now_ms, const TrackerConfig& config,
                        bool with_colors = true);
ObservationCues MakeObservationCues(const Observation& observation);

// CIELAB of MeanColor(colors) (through 8-bit sRGB); nullopt when empty.
std::optional<color::Lab> MeanLab(std::span<const color::Hsv> colors);

std::optional<double> FaceScore(const ObservationCues& o, const TrackCues& t);
std::optional<double> ColorScore(const ObservationCues& o, const TrackCues& t, double scale_de);
std::optional<double> PoseScore(const ObservationCues& o, const TrackCues& t);

// Eq. 3 renormalised over the present cues; 0 when none is present.
double CombineScores(const std::optional<double>& face, const std::optional<double>& color,
                     const std::optional<double>& pose, const TrackerConfig& config);

// Every cue and the general score of one pair.
Scores ScorePair(const ObservationCues& o, const TrackCues& t, const TrackerConfig& config);

// ScorePair(...).general when it can be >= threshold, else -infinity: skips
// the CIEDE2000 evaluations (most of a frame's cost) for pairs that provably
// stay below the threshold whatever their colour.
double AssociationScore(const ObservationCues& o, const TrackCues& t, const TrackerConfig& config,
                        double threshold);

}  // namespace pmf::tracking::internal
