#include "pmf/tracking/tracker.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "kalman.h"
#include "pmf/core/config_checks.h"
#include "pmf/core/uuid.h"
#include "scores.h"

namespace pmf::tracking {
namespace {

// Far beyond any real use; a typo like 2e9 would grow each track without bound.
constexpr int kMaxColorFifoSize = 10000;

core::Status CheckForget(const std::string& role, const ForgetConfig& forget) {
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("tracker", absl::StrCat("forget_", role, ".th_t_s"), forget.th_t_s));
  return core::CheckPositive("tracker", absl::StrCat("forget_", role, ".th_w"), forget.th_w);
}

double SecondsBetween(std::int64_t from_ms, std::int64_t to_ms) {
  return std::max<std::int64_t>(0, to_ms - from_ms) / 1000.0;
}

void PushColor(const std::optional<cv::Vec3b>& rgb, int fifo_size, std::vector<color::Hsv>* fifo) {
  if (!rgb) return;
  fifo->push_back(color::RgbToHsv(*rgb));
  const std::size_t keep = static_cast<std::size_t>(std::max(fifo_size, 1));
  if (fifo->size() > keep) fifo->erase(fifo->begin(), fifo->end() - keep);
}

}  // namespace

std::optional<double> MedianStature(const Track& track) {
  if (track.statures.empty()) return std::nullopt;
  std::vector<double> sorted = track.statures;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  if (sorted.size() % 2 == 1) return *middle;
  return (*middle + *std::max_element(sorted.begin(), middle)) / 2.0;
}

const ForgetConfig& TrackerConfig::forget(Role role) const {
  switch (role) {
    case Role::kOperator:
      return forget_operator;
    case Role::kVip:
      return forget_vip;
    case Role::kNone:
      break;
  }
  return forget_none;
}

core::Status TrackerConfig::Validate() const {
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("tracker", "face_weight", face_weight));
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("tracker", "color_weight", color_weight));
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("tracker", "pose_weight", pose_weight));
  if (!(face_weight + color_weight + pose_weight > 0.0)) {
    return absl::InvalidArgumentError("tracker face, colour and pose weights are all 0");
  }
  if (!(match_threshold >= 0.0 && match_threshold <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("tracker match_threshold must be in [0, 1], got ", match_threshold));
  }
  if (association != Association::kGreedy && association != Association::kHungarian) {
    return absl::InvalidArgumentError("tracker association is neither greedy nor Hungarian");
  }
  if (stature_fifo_size < 1 || stature_fifo_size > kMaxColorFifoSize) {
    return absl::InvalidArgumentError(absl::StrCat("tracker stature_fifo_size must be in [1, ",
                                                   kMaxColorFifoSize, "], got ",
                                                   stature_fifo_size));
  }
  if (color_fifo_size < 1 || color_fifo_size > kMaxColorFifoSize) {
    return absl::InvalidArgumentError(absl::StrCat("tracker color_fifo_size must be in [1, ",
                                                   kMaxColorFifoSize, "], got ", color_fifo_size));
  }
  PMF_RETURN_IF_ERROR(core::CheckPositive("tracker", "color_scale_de", color_scale_de));
  PMF_RETURN_IF_ERROR(
      core::CheckNonNegative("tracker", "process_noise_accel", process_noise_accel));
  PMF_RETURN_IF_ERROR(core::CheckPositive("tracker", "measurement_noise_m", measurement_noise_m));
  PMF_RETURN_IF_ERROR(core::CheckPositive("tracker", "low_rate_dt_s", low_rate_dt_s));
  PMF_RETURN_IF_ERROR(core::CheckPositive("tracker", "v_max_mps", v_max_mps));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("tracker", "initial_velocity_std_mps", initial_velocity_std_mps));
  PMF_RETURN_IF_ERROR(CheckForget("none", forget_none));
  PMF_RETURN_IF_ERROR(CheckForget("operator", forget_operator));
  return CheckForget("vip", forget_vip);
}

Tracker::Tracker(TrackerConfig config) : config_(std::move(config)) {}

std::vector<Assignment> Tracker::Update(std::span<const Observation> observations,
                                        std::int64_t now_ms) {
  // A late frame is taken as simultaneous with the last one, so that dt and
  // elapsed times never go negative.
  if (started_) now_ms = std::max(now_ms, now_ms_);
  now_ms_ = now_ms;
  started_ = true;

  Forget(now_ms);
  const int rows = static_cast<int>(observations.size());
  const int cols = static_cast<int>(tracks_.size());
  const std::vector<double> scores = ScoreMatrix(observations, now_ms);
  const std::vector<int> row_to_col =
      config_.association == TrackerConfig::Association::kHungarian
          ? AssignHungarian(scores, rows, cols, config_.match_threshold)
          : AssignGreedy(scores, rows, cols, config_.match_threshold);

  // Every cue of the matched pairs (the matrix holds only general, and -inf
  // for pruned pairs) before any track changes; then the updates.
  std::vector<Assignment> assignments(observations.size());
  for (int r = 0; r < rows; ++r) {
    Assignment& a = assignments[r];
    a.observation = r;
    const int c = row_to_col[r];
    if (c < 0) continue;
    a.track_id = tracks_[c].id;
    a.scores = Score(observations[r], tracks_[c], now_ms);
  }
  for (int r = 0; r < rows; ++r) {
    Assignment& a = assignments[r];
    if (const int c = row_to_col[r]; c >= 0) {
      UpdateTrack(observations[r], a.scores, now_ms, &tracks_[c]);
      mean_labs_[c] = MeanLabsOf(tracks_[c]);
    } else {
      a.new_track = true;
      a.scores.general = 1.0;
      a.track_id = NewTrack(observations[r], a.scores, now_ms).id;
    }
  }
  return assignments;
}

void Tracker::Forget(std::int64_t now_ms) {
  // forget < 0, i.e. eq. 4's argument < 1/e: a track of weight >= Th_w
  // lasts Th_t - 1/e (29.63 s of the original 30 s), one of weight w < Th_w
  // (Th_t - 1/e) * w / Th_w. NaN counts as forgotten.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (!(ForgetScoreOf(tracks_[i], now_ms) >= 0.0)) continue;
    if (kept != i) {
      tracks_[kept] = std::move(tracks_[i]);
      mean_labs_[kept] = std::move(mean_labs_[i]);
    }
    ++kept;
  }
  tracks_.erase(tracks_.begin() + kept, tracks_.end());
  mean_labs_.erase(mean_labs_.begin() + kept, mean_labs_.end());
}

Tracker::MeanLabs Tracker::MeanLabsOf(const Track& track) {
  return {internal::MeanLab(track.shirt_colors), internal::MeanLab(track.trousers_colors)};
}

std::vector<double> Tracker::ScoreMatrix(std::span<const Observation> observations,
                                         std::int64_t now_ms) const {
  std::vector<internal::ObservationCues> observed;
  observed.reserve(observations.size());
  for (const Observation& o : observations) observed.push_back(internal::MakeObservationCues(o));
  std::vector<internal::TrackCues> tracked;
  tracked.reserve(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    internal::TrackCues& cues = tracked.emplace_back(
        internal::MakeTrackCues(tracks_[i], now_ms, config_, /*with_colors=*/false));
    cues.shirt = mean_labs_[i].shirt;
    cues.trousers = mean_labs_[i].trousers;
  }

  std::vector<double> scores(observed.size() * tracked.size());
  double* out = scores.data();
  for (const internal::ObservationCues& o : observed) {
    for (const internal::TrackCues& t : tracked) {
      *out++ = internal::AssociationScore(o, t, config_, config_.match_threshold);
    }
  }
  return scores;
}

void Tracker::UpdateTrack(const Observation& observation, const Scores& scores, std::int64_t now_ms,
                          Track* track) const {
  const double dt_s = SecondsBetween(track->last_seen_ms, now_ms);
  track->weight += 1.0;
  track->last_seen_ms = now_ms;
  if (observation.position && track->has_position) {
    internal::Predict(dt_s, config_.process_noise_accel, &track->state, &track->covariance);
    internal::Correct(*observation.position, config_.measurement_noise_m, &track->state,
                      &track->covariance);
  } else if (observation.position) {
    internal::InitState(*observation.position, config_.measurement_noise_m,
                        config_.initial_velocity_std_mps, &track->state, &track->covariance);
    track->has_position = true;
  } else if (track->has_position) {
    // No measurement: the time update alone, so that the uncertainty keeps
    // growing with the time since the last position although last_seen moves.
    internal::Predict(dt_s, config_.process_noise_accel, &track->state, &track->covariance);
  }
  PushColor(observation.shirt_rgb, config_.color_fifo_size, &track->shirt_colors);
  PushColor(observation.trousers_rgb, config_.color_fifo_size, &track->trousers_colors);
  if (observation.stature_m) {
    track->statures.push_back(*observation.stature_m);
    const auto keep = static_cast<std::size_t>(config_.stature_fifo_size);
    if (track->statures.size() > keep) {
      track->statures.erase(track->statures.begin(), track->statures.end() - keep);
    }
  }
  if (observation.face_label && !observation.face_label->empty()) {
    FaceLabel& face = track->faces[*observation.face_label];
    face.weight += 1.0;
    face.last_ms = now_ms;
  }
  track->last_observation = observation;
  track->last_scores = scores;
}

const Track& Tracker::NewTrack(const Observation& observation, const Scores& scores,
                               std::int64_t now_ms) {
  Track& track = tracks_.emplace_back();
  track.id = core::NewUuidV4();
  track.first_seen_ms = now_ms;
  track.last_seen_ms = now_ms;
  // Weight 0 plus the first observation's update: weight 1, the filter at the
  // position, one colour in each FIFO, the face label at weight 1.
  UpdateTrack(observation, scores, now_ms, &track);
  mean_labs_.push_back(MeanLabsOf(track));
  return track;
}

Scores Tracker::Score(const Observation& observation, const Track& track,
                      std::int64_t now_ms) const {
  return internal::ScorePair(internal::MakeObservationCues(observation),
                             internal::MakeTrackCues(track, now_ms, config_), config_);
}

std::vector<const Track*> Tracker::Tracks() const {
  std::vector<const Track*> tracks;
  tracks.reserve(tracks_.size());
  for (const Track& t : tracks_) tracks.push_back(&t);
  std::sort(tracks.begin(), tracks.end(), [](const Track* a, const Track* b) {
    if (a->last_seen_ms != b->last_seen_ms) return a->last_seen_ms > b->last_seen_ms;
    return a->id < b->id;
  });
  return tracks;
}

const Track* Tracker::Find(std::string_view id) const {
  for (const Track& t : tracks_) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

double Tracker::ForgetScoreOf(const Track& track, std::int64_t now_ms) const {
  return ForgetScore(config_.forget(track.role), track.weight,
                     SecondsBetween(track.last_seen_ms, now_ms));
}

bool Tracker::SetRole(std::string_view id, Role role) {
  for (Track& t : tracks_) {
    if (t.id != id) continue;
    t.role = role;
    return true;
  }
  return false;
}

int Tracker::Reset() {
  const int removed = static_cast<int>(tracks_.size());
  tracks_.clear();
  mean_labs_.clear();
  // Nothing is left whose times a restarted clock could contradict, and a
  // replay after a reset must not be clamped to the old stream's time.
  started_ = false;
  now_ms_ = 0;
  return removed;
}

}  // namespace pmf::tracking
