// The people tracker (paper 001 section 4, reference.md 3.7): the robot's
// memory of who is around. Each frame's observations are associated with
// tracks by general_score = w0 face + w1 colour + w2 pose, renormalised over
// the cues both sides have; unmatched observations start new tracks; tracks
// fade on the forgetting curve of eq. 4, per role.
//
// Free of gRPC and of the other stages: an observation carries whatever the
// pipeline found (position, face identity, dominant clothing colours), any of
// which may be missing. Time comes from the caller (request timestamps), so
// a replay gives the same tracks every time.
//
// Frames: positions are metres in the robot frame (x forward, y left).
// Not thread-safe: the server holds one tracker per stream behind a mutex.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pmf/color/color_space.h"
#include "pmf/core/status.h"

namespace pmf::tracking {

enum class Role { kNone, kOperator, kVip };

// One person seen in one frame.
struct Observation {
  std::optional<Eigen::Vector2d> position;  // [m] robot frame
  // Gallery identity id of the face (empty/nullopt = no face seen or not
  // identified) and the match confidence in [0, 1].
  std::optional<std::string> face_label;
  float face_confidence = 0.0f;
  // Dominant colour of each clothing region, 8-bit sRGB (R, G, B).
  std::optional<cv::Vec3b> shirt_rgb;
  std::optional<cv::Vec3b> trousers_rgb;
  std::optional<double> stature_m;  // [m] body height of this frame (geometry/stature.h)
};

// Forgetting (eq. 4) parameters of one role.
struct ForgetConfig {
  double th_t_s = 30.0;  // [s] longest a track is kept without an update (original 30 s)
  double th_w = 10.0;    // [observations] weight from which the full th_t_s applies (original 10)
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("forget_after_s", th_t_s);
    f("forget_full_weight", th_w);
  }
};

struct TrackerConfig {
  // Paper weights (footnote 4): face 0.5, colour 0.15, pose 0.35.
  double face_weight = 0.5;
  double color_weight = 0.15;
  double pose_weight = 0.35;
  // general_score at or above which an observation joins a track; below, it
  // starts a new one (original code: 0.2).
  double match_threshold = 0.2;
  enum class Association { kGreedy /* paper */, kHungarian } association = Association::kGreedy;
  // As a config file spells them.
  static constexpr std::array<std::pair<Association, std::string_view>, 2> kAssociationNames{
      {{Association::kGreedy, "greedy"}, {Association::kHungarian, "hungarian"}}};
  int color_fifo_size = 20;  // dominant colours remembered per region (original 20)
  // Body heights remembered per track; the track's height is their median:
  // one frame's height moves with MoveNet's keypoint noise (2 px of noise on
  // a head at 3 m is ~2 %) and with a slouch or a step, the median over ~1.5 s
  // at 10 Hz does not.
  int stature_fifo_size = 15;
  // Colour score = exp(-dE / color_scale_de), dE = CIEDE2000 between the
  // observation and the track's mean colour (circular mean of hue).
  double color_scale_de = 10.0;
  // Constant-velocity Kalman filter on the map position (u = 0).
  // [m/s^2] std of the acceleration, constant within a step and white
  // between steps (discrete white-noise acceleration model).
  double process_noise_accel = 2.0;
  double measurement_noise_m = 0.3;  // [m] std of a position from limb calibration
  // A track last seen longer ago than this (dt = now - last_seen) is scored
  // by eq. 5 (a v_max * dt gate) instead of the filter: its motion model
  // drifts over long gaps. Known weakness (tests/tracking/scenario_test.cc,
  // sit_walk_turn and crowd6): at 10 Hz a track hidden for 1.5 s then scores
  // 1 against anyone within the gate and can take a live neighbour's
  // observation; see the closing note of issue 5 for the variants measured.
  double low_rate_dt_s = 1.0;  // [s]
  double v_max_mps = 5.0;      // [m/s] fastest human considered (paper)
  // [m/s] std of a new track's velocity: unknown at the first sighting, so
  // wide (a brisk walk is ~1.5 m/s) and the second sighting sets it.
  double initial_velocity_std_mps = 2.0;
  ForgetConfig forget_none{30.0, 10.0};
  ForgetConfig forget_operator{300.0, 10.0};
  ForgetConfig forget_vip{600.0, 10.0};
  const ForgetConfig& forget(Role role) const;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("face_weight", face_weight);
    f("color_weight", color_weight);
    f("pose_weight", pose_weight);
    f("match_threshold", match_threshold);
    f("association", association, kAssociationNames);
    f.Prefix("", forget_none);
    f.Prefix("operator_", forget_operator);
    f.Prefix("vip_", forget_vip);
    f("color_fifo_size", color_fifo_size);
    f("stature_fifo_size", stature_fifo_size);
    f("color_scale_de", color_scale_de);
    f("process_noise_accel", process_noise_accel);
    f("measurement_noise_m", measurement_noise_m);
    f("low_rate_dt_s", low_rate_dt_s);
    f("v_max_mps", v_max_mps);
    f("initial_velocity_std_mps", initial_velocity_std_mps);
  }
  core::Status Validate() const;
};

// The cues of one (observation, track) pair; a cue is nullopt when one side
// lacks it. general is renormalised over the present cues (0 if none).
struct Scores {
  double general = 0.0;
  std::optional<double> face, color, pose;
};

struct FaceLabel {
  double weight = 0.0;  // [observations] with this label
  std::int64_t last_ms = 0;
};

struct Track {
  std::string id;  // UUID v4
  Role role = Role::kNone;
  double weight = 0.0;  // [observations] that updated it
  std::int64_t first_seen_ms = 0;
  std::int64_t last_seen_ms = 0;
  Observation last_observation;
  Scores last_scores;  // of the observation that last updated it
  // Kalman state [x, y, vx, vy] ([m], [m/s]) and covariance; valid when
  // has_position.
  bool has_position = false;
  Eigen::Vector4d state = Eigen::Vector4d::Zero();
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
  std::map<std::string, FaceLabel, std::less<>> faces;
  std::vector<color::Hsv> shirt_colors;     // FIFO, oldest first
  std::vector<color::Hsv> trousers_colors;  // FIFO, oldest first
  std::vector<double> statures;             // [m] FIFO, oldest first
};

// [m] The median of the track's remembered body heights; nullopt when none
// was measured.
std::optional<double> MedianStature(const Track& track);

// observation -> the track it updated (or created).
struct Assignment {
  int observation = 0;  // index into Update's span
  std::string track_id;
  bool new_track = false;
  Scores scores;  // general = 1 for a new track's first observation
};

// forget(T) of eq. 4; -infinity when the log's argument is <= 0.
double ForgetScore(const ForgetConfig& config, double weight, double elapsed_s);

// Circular mean of hues (unit vectors weighted by saturation, so a gray does
// not pull the hue; hue 0 when the resultant vanishes), plain means of
// saturation and value. All zero for no colours.
color::Hsv MeanColor(std::span<const color::Hsv> colors);

// The two association methods on a rows x cols score matrix (row-major; rows
// = observations, cols = tracks oldest first). Returns, per row, the column
// it takes or -1. Pairs scoring below `threshold` (or NaN) are never
// assigned; each row and each column is used at most once.
// Greedy (paper): repeatedly the highest remaining pair; ties go to the lower
// row, then the lower (older) column.
std::vector<int> AssignGreedy(std::span<const double> scores, int rows, int cols, double threshold);
// Hungarian: the assignment maximising the total score of its pairs.
std::vector<int> AssignHungarian(std::span<const double> scores, int rows, int cols,
                                 double threshold);

class Tracker {
 public:
  explicit Tracker(TrackerConfig config);

  // One frame at now_ms: forgets outdated tracks, scores every (observation,
  // track) pair, associates (greedy or Hungarian, each side at most once),
  // updates matched tracks and creates new ones. Assignments in observation
  // order. A now_ms earlier than the last frame is treated as equal.
  std::vector<Assignment> Update(std::span<const Observation> observations, std::int64_t now_ms);

  // Scores of an observation against a track without changing anything.
  Scores Score(const Observation& observation, const Track& track, std::int64_t now_ms) const;

  // Live tracks, most recently seen first.
  std::vector<const Track*> Tracks() const;
  const Track* Find(std::string_view id) const;
  double ForgetScoreOf(const Track& track, std::int64_t now_ms) const;
  bool SetRole(std::string_view id, Role role);  // false for an unknown id
  // Removes every track; returns how many. Also restarts the clock, so a
  // replay from earlier timestamps starts afresh.
  int Reset();
  const TrackerConfig& config() const { return config_; }

 private:
  // The steps of Update: drop the tracks eq. 4 forgets, score every pair
  // (row-major, observations x tracks), update a matched track, start one.
  void Forget(std::int64_t now_ms);
  std::vector<double> ScoreMatrix(std::span<const Observation> observations,
                                  std::int64_t now_ms) const;
  void UpdateTrack(const Observation& observation, const Scores& scores, std::int64_t now_ms,
                   Track* track) const;
  const Track& NewTrack(const Observation& observation, const Scores& scores, std::int64_t now_ms);

  // CIELAB of the mean colour of each FIFO (nullopt when empty).
  struct MeanLabs {
    std::optional<color::Lab> shirt, trousers;
  };
  static MeanLabs MeanLabsOf(const Track& track);

  TrackerConfig config_;
  std::vector<Track> tracks_;  // oldest first (the greedy tie-break)
  // Parallel to tracks_, refreshed when a track's FIFOs change: the mean
  // colours of 200 tracks recomputed every frame would cost more than the
  // scoring itself.
  std::vector<MeanLabs> mean_labs_;
  std::int64_t now_ms_ = 0;  // of the last frame, when started_
  bool started_ = false;
};

}  // namespace pmf::tracking
