// The wheelchair's follow controller (paper 000 sections 2.2 and 4.3,
// reference.md 3.9): once per cycle it takes the odometry pose and, when the
// identifier found the target, the target's floor position; it filters the
// target (TargetFilter) and returns a velocity command (linear, angular) that
// keeps the target ahead at a social distance, within speed and acceleration
// limits.
//
// States:
//   kFollowing  the target was identified in this frame; drive toward it.
//   kPredicting not identified for less than predict_for_s: drive toward the
//               filter's predicted position (paper 4.3: through an occlusion
//               or a failed identification the robot "moved toward the target
//               person's position predicted by the EKF").
//   kLost       not identified for predict_for_s or longer, or never seen:
//               decelerate to zero within the limits and wait; the next
//               identification resumes kFollowing.
//   kStopped    Stop() was called: decelerate to zero within the limits and
//               stay there, even when the target is identified again (a stop
//               the passenger asked for must not be undone by the camera),
//               until Reset().
//
// Control law (kFollowing and kPredicting, on the filtered estimate at
// distance d and bearing b):
//   linear  = (the target's radial speed fed forward
//              + linear_gain_per_s (d - desired_distance_m)) max(cos b, 0),
//             capped so that braking from it, one cycle_s late, ends at
//             min_distance_m;
//   angular = angular_gain_per_s b + the bearing rate that the target's and
//             the robot's own motion cause.
// Both are then clamped to the speed range and stepped from the previous
// command by at most accel * dt.
//
// Limits: every command is within |linear| <= max_linear_mps (forward) /
// max_reverse_mps (backward), |angular| <= max_angular_radps, and differs
// from the previous command by at most accel * dt, dt the time since the
// previous Update (capped at 2 cycle_s, so a stalled caller does not unlock a
// big step). The robot is assumed at rest before the first Update, which has
// no dt and so returns zero; the ramp starts on the second.
//
// Bad input never crashes and never yields a jump; FollowOutput::input_status
// then says what was wrong (INVALID_ARGUMENT):
//   - a non-finite or backward time rejects the frame: state, filter and
//     clock are left alone and the command ramps toward zero by one cycle_s
//     of the limits (the real interval is unknown);
//   - non-finite odometry: the observation cannot be placed, so it is dropped,
//     the states advance as if the target was not seen, and the command ramps
//     toward zero within the limits;
//   - a non-finite observation is dropped as if none came.
//
// Not in here: obstacle avoidance (the paper's laser local map and motion
// planner, section 2.2). The base needs its own safety layer. Not
// thread-safe: the server holds one controller per Follow stream.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/follow/target_filter.h"

namespace pmf::follow {

enum class FollowState { kFollowing, kPredicting, kLost, kStopped };

// "following", "predicting", "lost", "stopped".
std::string_view FollowStateName(FollowState state);

// The identifier's target candidate in one frame.
struct TargetObservation {
  double x_m = 0, y_m = 0;  // [m] floor position, robot frame (x forward, y left)
  double score = 0;         // identification score (reference.md 3.8): >= 1 = target
};

struct VelocityCommand {
  double linear_mps = 0;     // [m/s] forward > 0
  double angular_radps = 0;  // [rad/s] counter-clockwise (left) > 0
};

struct FollowConfig {
  // [m] distance kept to the target (the paper keeps a social distance but
  // gives no number). 1.2 m: the outer edge of Hall's personal zone
  // (0.45-1.2 m), and close to the 1 m at which the appearance model is
  // recorded (reference.md 3.8), so the identifier sees the target at the
  // scale it knows. Nearer, a walker crossing sideways leaves a +-30 degree
  // view within a 500 ms cycle.
  double desired_distance_m = 1.2;
  // [m] the closest the robot plans to come to a target that stops dead: the
  // forward speed is capped so that braking at max_linear_accel_mps2, one
  // cycle_s late, ends this far away. 0.6 m stays clear of Hall's intimate
  // zone (< 0.45 m) with room for the position noise.
  double min_distance_m = 0.6;
  // [m/s] forward speed limit. The paper's robot averaged about 0.3 m/s
  // (section 4.3); people walk at 0.3-0.6 m/s when being followed, and the
  // robot must be faster than the target to close a gap after a turn or an
  // occlusion, hence 0.7 m/s (a powered wheelchair does ~1.7 m/s).
  double max_linear_mps = 0.7;
  // [m/s] backward speed limit. 0 = never reverse: the stereo camera and the
  // laser look forward, nothing watches behind the chair and its passenger,
  // so a target closer than desired_distance_m makes the robot stop (and keep
  // turning toward them) rather than back away. Raise to ~0.1 m/s only on a
  // base with rear sensing.
  double max_reverse_mps = 0.0;
  // [m/s^2] |change of linear speed| / dt, speeding up and braking: the
  // paper restricts both (section 4.3); 0.5 m/s^2 is a comfortable rate for a
  // seated passenger (public transport designs for ~1 m/s^2).
  double max_linear_accel_mps2 = 0.5;
  // [rad/s] turn-rate limit: fast enough to keep a walker turning a corner at
  // 1.2 m inside the camera's view, slow enough to keep the lateral
  // acceleration at full speed near 0.5 m/s^2 (0.7 m/s * 0.8 rad/s).
  double max_angular_radps = 0.8;
  // [rad/s^2] |change of turn rate| / dt: full turn rate within ~0.5 s.
  double max_angular_accel_radps2 = 1.5;
  // [1/s] linear speed per metre of distance error: the gap closes with a
  // time constant of ~1.7 s, 3 cycles of the paper's 500 ms, so a 500 ms
  // cycle still samples it well (k dt = 0.3 << 2).
  double linear_gain_per_s = 0.6;
  // [1/s] turn rate per radian of bearing: time constant ~0.8 s (k dt = 0.6
  // at 500 ms).
  double angular_gain_per_s = 1.2;
  // Fraction [0, 1] of the target's filtered velocity fed forward: with 0
  // the robot trails a walker at v / linear_gain_per_s beyond the desired
  // distance (0.8 m at 0.5 m/s); with 1 it matches the walker's speed.
  double velocity_feedforward = 1.0;
  // An observation scoring below this is not the target (reference.md 3.8).
  double min_score = 1.0;
  // [s] how long the robot drives toward the predicted position after the
  // last identification. The paper bridged short misses this way (section
  // 4.3: an occlusion by a passer-by, #151-158, and one failed
  // identification, #202); 3 s covers a passer-by crossing, and bounds how
  // far a walker who turned unseen can be from the prediction (1.5 m at
  // 0.5 m/s).
  double predict_for_s = 3.0;
  // [s] after this long unseen the filter is dropped (FollowOutput::target
  // becomes empty): a constant-velocity extrapolation of a walker means
  // nothing after a few seconds, and the next identification starts afresh.
  double forget_after_s = 10.0;
  // [s] expected time between Updates (the paper's cycle, section 2.2:
  // 500 ms); set it to the real one. It is the reaction time of the braking
  // cap (min_distance_m), and stands in where the real interval is missing
  // or implausible: a frame with an unusable time ramps down by one cycle_s
  // of deceleration, and dt is capped at 2 cycle_s for the acceleration
  // limits.
  double cycle_s = 0.5;
  TargetFilterConfig filter;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("desired_distance_m", desired_distance_m);
    f("min_distance_m", min_distance_m);
    f("max_linear_mps", max_linear_mps);
    f("max_reverse_mps", max_reverse_mps);
    f("max_linear_accel_mps2", max_linear_accel_mps2);
    f("max_angular_radps", max_angular_radps);
    f("max_angular_accel_radps2", max_angular_accel_radps2);
    f("linear_gain_per_s", linear_gain_per_s);
    f("angular_gain_per_s", angular_gain_per_s);
    f("velocity_feedforward", velocity_feedforward);
    f("min_score", min_score);
    f("predict_for_s", predict_for_s);
    f("forget_after_s", forget_after_s);
    f("cycle_s", cycle_s);
    f.Section("filter", filter);
  }
  core::Status Validate() const;
};

struct FollowOutput {
  FollowState state = FollowState::kLost;
  // This frame's observation scored as the target and the filter took it.
  bool target_seen = false;
  // The filtered target in this frame's robot frame; empty before the first
  // identification, after forget_after_s unseen, or when the odometry is bad.
  std::optional<TargetEstimate> target;
  VelocityCommand command;
  double score = 0;  // this frame's observation score (0 when none)
  // [s] since the target was last seen; +infinity when never.
  double time_since_seen_s = std::numeric_limits<double>::infinity();
  // OK, or INVALID_ARGUMENT naming the input that was rejected or dropped.
  core::Status input_status;
};

class FollowController {
 public:
  static core::StatusOr<std::unique_ptr<FollowController>> Create(const FollowConfig& config);

  // One cycle at `time_s` [s] (any epoch, non-decreasing) with the robot's
  // odometry pose and, when the identifier picked a candidate, its
  // observation.
  FollowOutput Update(double time_s, const Odometry& odometry,
                      std::optional<TargetObservation> observation);

  // -> kStopped, effective from the next Update: no more pursuit; the
  // commands brake to zero at the limits (an immediate zero would jolt the
  // passenger and may skid the base; an emergency stop is the base's job).
  void Stop();

  // Forgets the target and leaves kStopped (-> kLost until the next
  // identification). The last command and time are kept, so a Reset while
  // moving still ramps.
  void Reset();

  FollowState state() const { return state_; }
  const FollowConfig& config() const { return config_; }

 private:
  explicit FollowController(const FollowConfig& config);

  bool UsableTime(double time_s) const;
  FollowOutput RejectTime(double time_s);
  bool Observe(double time_s, const Odometry& odometry,
               const std::optional<TargetObservation>& observation, FollowOutput* output);
  FollowState NextState(bool seen, double time_s) const;
  void ForgetIfStale(double time_s);
  VelocityCommand Desired(const std::optional<TargetEstimate>& target) const;
  void ApplyLimits(const VelocityCommand& desired, double dt_s);

  FollowConfig config_;
  TargetFilter filter_;
  FollowState state_ = FollowState::kLost;
  std::optional<double> last_time_s_;  // [s] of the previous accepted frame
  std::optional<double> last_seen_s_;  // [s] of the last identification
  VelocityCommand command_;            // the previous command (zero at rest)
};

}  // namespace pmf::follow
