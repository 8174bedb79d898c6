#include "scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <set>

namespace pmf::tracking::scenario {
namespace {

// Position on a segment at t_s (linear for a walk).
Point Lerp(const Segment& segment, double t_s) {
  const double span = segment.t1_s - segment.t0_s;
  if (span <= 0.0) return segment.from;
  const double f = std::clamp((t_s - segment.t0_s) / span, 0.0, 1.0);
  return segment.from + f * (segment.to - segment.from);
}

// `segment` restricted to [t0_s, t1_s) (which must overlap it).
Segment Slice(const Segment& segment, double t0_s, double t1_s) {
  Segment piece = segment;
  piece.t0_s = std::max(segment.t0_s, t0_s);
  piece.t1_s = std::min(segment.t1_s, t1_s);
  piece.from = Lerp(segment, piece.t0_s);
  piece.to = Lerp(segment, piece.t1_s);
  return piece;
}

std::uint8_t Clamp8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

class Noise {
 public:
  Noise(const NoiseConfig& config, std::uint32_t seed) : config_(config), rng_(seed) {}

  bool Chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  double Gauss(double sigma) {
    return sigma > 0.0 ? std::normal_distribution<double>(0.0, sigma)(rng_) : 0.0;
  }
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  std::mt19937& rng() { return rng_; }

  // Range error along the line of sight, a smaller one across it.
  Point Position(const Point& truth) {
    const double d = truth.norm();
    if (d < 1e-6) return truth;
    const Point radial = truth / d;
    const Point across(-radial.y(), radial.x());
    // Drawn in separate statements: the order of two calls in one expression
    // is unspecified, and gcc and clang pick different ones (the same seed
    // gave different scenarios in the clang sanitizer build).
    const double across_error = Gauss(config_.bearing_sigma_per_m * d);
    const double range_error = Gauss(config_.range_sigma_per_m * d);
    return truth + range_error * radial + across_error * across;
  }

  Rgb Color(const Rgb& truth, const Rgb& background) {
    const Rgb& base = Chance(config_.wrong_color_rate) ? background : truth;
    Rgb out;
    for (int c = 0; c < 3; ++c) out[c] = Clamp8(base[c] + Gauss(config_.color_sigma));
    return out;
  }

 private:
  const NoiseConfig& config_;
  std::mt19937 rng_;
};

// Angular half-width [rad] of a body at `position`.
double HalfWidth(const Point& position, double half_width_m) {
  return std::atan2(half_width_m, std::max(position.norm(), 1e-6));
}

// True when the person at `far` is more than half hidden behind the one at
// `near` (nearer to the robot).
bool Hides(const Point& near, const Point& far, double half_width_m) {
  if (near.norm() >= far.norm()) return false;
  const double a_near = std::atan2(near.y(), near.x());
  const double a_far = std::atan2(far.y(), far.x());
  const double w_near = HalfWidth(near, half_width_m);
  const double w_far = HalfWidth(far, half_width_m);
  const double overlap =
      std::min(a_near + w_near, a_far + w_far) - std::max(a_near - w_near, a_far - w_far);
  return overlap > w_far;
}

void Shuffle(Frame& frame, std::mt19937& rng) {
  std::vector<int> order(frame.observations.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  Frame shuffled;
  shuffled.now_ms = frame.now_ms;
  for (int i : order) {
    shuffled.observations.push_back(frame.observations[i]);
    shuffled.truth.push_back(frame.truth[i]);
  }
  frame = std::move(shuffled);
}

}  // namespace

std::optional<PersonState> Person::At(double t_s) const {
  for (const Segment& segment : segments) {
    if (t_s < segment.t0_s || t_s >= segment.t1_s) continue;
    PersonState state;
    state.position = Lerp(segment, t_s);
    state.face_visible = !segment.face_hidden;
    state.trousers_visible = !segment.trousers_hidden;
    return state;
  }
  return std::nullopt;
}

PersonBuilder::PersonBuilder(int id, std::string name) {
  person_.id = id;
  person_.name = std::move(name);
}

PersonBuilder& PersonBuilder::Shirt(Rgb rgb) {
  person_.shirt = rgb;
  return *this;
}

PersonBuilder& PersonBuilder::Trousers(Rgb rgb) {
  person_.trousers = rgb;
  return *this;
}

PersonBuilder& PersonBuilder::Face(std::string label) {
  person_.face_label = std::move(label);
  return *this;
}

PersonBuilder& PersonBuilder::Appear(double t_s, Point at) {
  t_s_ = t_s;
  at_ = at;
  return *this;
}

PersonBuilder& PersonBuilder::Add(Segment::Kind kind, Point to, double t1_s, bool face_hidden,
                                  bool trousers_hidden) {
  Segment segment;
  segment.kind = kind;
  segment.t0_s = t_s_;
  segment.t1_s = t1_s;
  segment.from = at_;
  segment.to = to;
  segment.face_hidden = face_hidden;
  segment.trousers_hidden = trousers_hidden;
  if (t1_s > t_s_) person_.segments.push_back(segment);
  t_s_ = std::max(t_s_, t1_s);
  at_ = to;
  return *this;
}

PersonBuilder& PersonBuilder::WalkTo(Point to, double t1_s) {
  return Add(Segment::Kind::kWalk, to, t1_s, false, false);
}

PersonBuilder& PersonBuilder::Walk(Point from, Point to, double t0_s, double t1_s) {
  Appear(t0_s, from);
  return WalkTo(to, t1_s);
}

PersonBuilder& PersonBuilder::StandUntil(double t1_s) {
  return Add(Segment::Kind::kStand, at_, t1_s, false, false);
}

PersonBuilder& PersonBuilder::SitUntil(double t1_s, bool trousers_hidden) {
  return Add(Segment::Kind::kSit, at_, t1_s, false, trousers_hidden);
}

PersonBuilder& PersonBuilder::TurnBackUntil(double t1_s) {
  return Add(Segment::Kind::kStand, at_, t1_s, true, false);
}

PersonBuilder& PersonBuilder::FaceHidden(double t0_s, double t1_s) {
  // Split the segments at t0_s and t1_s so that the flag covers exactly the
  // interval.
  std::vector<Segment> split;
  for (const Segment& segment : person_.segments) {
    const double cuts[] = {segment.t0_s, std::clamp(t0_s, segment.t0_s, segment.t1_s),
                           std::clamp(t1_s, segment.t0_s, segment.t1_s), segment.t1_s};
    for (int i = 0; i < 3; ++i) {
      if (cuts[i + 1] <= cuts[i]) continue;
      Segment piece = Slice(segment, cuts[i], cuts[i + 1]);
      if (i == 1) piece.face_hidden = true;
      split.push_back(piece);
    }
  }
  person_.segments = std::move(split);
  return *this;
}

PersonBuilder& PersonBuilder::Leave() {
  // Nothing to record: a gap until the next Appear is time away.
  return *this;
}

std::vector<Frame> Generate(const Scenario& scenario, const NoiseConfig& config,
                            std::uint32_t seed) {
  Noise noise(config, seed);
  std::vector<std::string> labels;
  for (const Person& person : scenario.people) {
    if (person.face_label) labels.push_back(*person.face_label);
  }
  // A wrong identification may also be a face the scene never showed.
  labels.push_back("id-stranger");

  std::vector<Frame> frames;
  for (int k = 0;; ++k) {
    const double t_s = k / scenario.rate_hz;
    if (t_s >= scenario.duration_s) break;
    Frame frame;
    frame.now_ms = kEpochMs + std::llround(t_s * 1000.0);

    std::vector<std::pair<const Person*, PersonState>> present;
    for (const Person& person : scenario.people) {
      if (auto state = person.At(t_s)) present.emplace_back(&person, *state);
    }
    for (const auto& entry : present) {
      // Named, not a structured binding: clang 14 (the sanitizer builds)
      // cannot capture those in the lambda below.
      const Person* person = entry.first;
      const PersonState& state = entry.second;
      if (config.occlusion && std::any_of(present.begin(), present.end(), [&](const auto& other) {
            return other.first != person &&
                   Hides(other.second.position, state.position, config.body_half_width_m);
          })) {
        continue;
      }
      if (noise.Chance(config.miss_rate)) continue;

      Observation observation;
      observation.position = noise.Position(state.position);
      if (person->face_label && state.face_visible && !noise.Chance(config.face_dropout_rate)) {
        std::string label = *person->face_label;
        if (noise.Chance(config.wrong_face_rate)) {
          std::vector<std::string> others;
          for (const std::string& l : labels) {
            if (l != label) others.push_back(l);
          }
          label =
              others[std::uniform_int_distribution<std::size_t>(0, others.size() - 1)(noise.rng())];
        }
        observation.face_label = std::move(label);
        observation.face_confidence = static_cast<float>(noise.Uniform(0.6, 0.95));
      }
      observation.shirt_rgb = noise.Color(person->shirt, scenario.background);
      if (state.trousers_visible) {
        observation.trousers_rgb = noise.Color(person->trousers, scenario.background);
      }
      frame.observations.push_back(std::move(observation));
      frame.truth.push_back(person->id);
    }
    Shuffle(frame, noise.rng());
    frames.push_back(std::move(frame));
  }
  return frames;
}

std::vector<Frame> Reshuffle(std::vector<Frame> frames, std::uint32_t seed) {
  std::mt19937 rng(seed);
  for (Frame& frame : frames) Shuffle(frame, rng);
  return frames;
}

ReplayResult Replay(std::span<const Frame> frames, const TrackerConfig& config) {
  Tracker tracker(config);
  ReplayResult result;
  for (const Frame& frame : frames) {
    const std::vector<Assignment> assignments = tracker.Update(frame.observations, frame.now_ms);
    std::map<int, std::string> assigned;
    std::set<int> seen;
    for (const Assignment& assignment : assignments) {
      const int i = assignment.observation;
      if (i < 0 || i >= static_cast<int>(frame.truth.size()) || !seen.insert(i).second) continue;
      assigned[frame.truth[i]] = assignment.track_id;
      if (assignment.new_track) ++result.tracks_created;
    }
    result.observations += static_cast<int>(frame.observations.size());
    result.unassigned += static_cast<int>(frame.observations.size() - seen.size());
    result.assigned.push_back(std::move(assigned));
    result.now_ms.push_back(frame.now_ms);
  }
  return result;
}

std::vector<std::pair<std::int64_t, std::string>> TrackIdsOf(const ReplayResult& replay,
                                                             int person_id) {
  std::vector<std::pair<std::int64_t, std::string>> ids;
  for (std::size_t f = 0; f < replay.assigned.size(); ++f) {
    const auto it = replay.assigned[f].find(person_id);
    if (it != replay.assigned[f].end()) ids.emplace_back(replay.now_ms[f], it->second);
  }
  return ids;
}

Metrics Evaluate(const ReplayResult& replay) {
  Metrics metrics;
  metrics.frames = static_cast<int>(replay.assigned.size());
  metrics.observations = replay.observations;
  metrics.tracks_created = replay.tracks_created;
  metrics.misses = replay.unassigned;

  // counts[track][person] = observations of the person the track took.
  std::map<std::string, std::map<int, int>> counts;
  std::map<int, std::map<std::string, int>> per_person_counts;
  std::map<int, std::string> last_track;
  for (const auto& frame : replay.assigned) {
    for (const auto& [person, track] : frame) {
      ++counts[track][person];
      ++per_person_counts[person][track];
      PersonMetrics& pm = metrics.per_person[person];
      ++pm.observations;
      // CLEAR-MOT compares with the last known correspondence, across gaps
      // too; a change back to an earlier track is a switch as well.
      const auto last = last_track.find(person);
      if (last != last_track.end() && last->second != track) ++pm.id_switches;
      last_track[person] = track;
    }
  }

  std::set<std::string> majority_tracks;
  for (auto& [person, pm] : metrics.per_person) {
    const auto& by_track = per_person_counts[person];
    pm.fragmentations = static_cast<int>(by_track.size()) - 1;
    int best = -1;
    for (const auto& [track, n] : by_track) {
      if (n > best) {
        best = n;
        pm.majority_track = track;
      }
    }
    majority_tracks.insert(pm.majority_track);
    metrics.id_switches += pm.id_switches;
    metrics.fragmentations += pm.fragmentations;
  }

  for (const auto& [track, by_person] : counts) {
    if (!majority_tracks.contains(track)) ++metrics.false_tracks;
    int best = -1, total = 0;
    for (const auto& [person, n] : by_person) {
      best = std::max(best, n);
      total += n;
    }
    metrics.false_positives += total - best;
  }

  const int errors = metrics.misses + metrics.false_positives + metrics.id_switches;
  metrics.mota =
      metrics.observations > 0 ? 1.0 - static_cast<double>(errors) / metrics.observations : 1.0;
  return metrics;
}

void PrintHeader() {
  std::printf("%-18s %-16s %6s %6s %6s %5s %5s %6s %6s %4s %7s\n", "scenario", "config", "frames",
              "obs", "tracks", "idsw", "frag", "falseT", "fp", "miss", "MOTA");
}

void PrintRow(const std::string& scenario, const std::string& config, const Metrics& metrics) {
  std::printf("%-18s %-16s %6d %6d %6d %5d %5d %6d %6d %4d %7.4f\n", scenario.c_str(),
              config.c_str(), metrics.frames, metrics.observations, metrics.tracks_created,
              metrics.id_switches, metrics.fragmentations, metrics.false_tracks,
              metrics.false_positives, metrics.misses, metrics.mota);
  std::fflush(stdout);
}

}  // namespace pmf::tracking::scenario
