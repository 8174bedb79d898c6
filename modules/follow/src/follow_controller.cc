#include "pmf/follow/follow_controller.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "pmf/core/config_checks.h"

namespace pmf::follow {
namespace {

// [m] floor for the distance that divides lateral speeds into turn rates:
// below it the target is touching the robot and the ratio only amplifies
// noise.
constexpr double kMinTurnDistanceM = 0.3;

bool IsFinite(const TargetObservation& observation) {
  return std::isfinite(observation.x_m) && std::isfinite(observation.y_m) &&
         std::isfinite(observation.score);
}

// `value` moved toward `target` by at most `step` (>= 0).
double StepToward(double value, double target, double step) {
  return std::clamp(target, value - step, value + step);
}

// [m/s] the fastest forward speed from which the robot can still stop
// before min_distance_m of a target that stops dead at distance d_m, with
// the command held for one cycle_s before braking starts: the largest v with
// v cycle_s + v^2 / (2 a) <= d_m - min_distance_m.
double BrakingSpeed(double d_m, const FollowConfig& config) {
  const double a = config.max_linear_accel_mps2, t = config.cycle_s;
  const double room = std::max(d_m - config.min_distance_m, 0.0);
  return a * (std::sqrt(t * t + 2.0 * room / a) - t);
}

// Pursuit of the target at the desired distance. With b the bearing and d
// the distance, the target's floor velocity split into radial v_r and
// perpendicular v_p parts, and the robot's forward speed v:
//   d' = v_r - v cos b,   b' = (v_p + v sin b) / d - w.
// Linear: the walker's radial speed fed forward plus a proportional pull on
// the distance error, scaled by cos b so the robot slows down while the
// target is off to the side (and does not drive at all while it is beside
// or behind). Angular: the bearing rates of both motions fed forward plus a
// proportional pull on the bearing.
VelocityCommand Pursue(const TargetEstimate& target, double previous_linear_mps,
                       const FollowConfig& config) {
  const double d = target.distance_m();
  const double b = target.bearing_rad();
  const double cos_b = std::cos(b), sin_b = std::sin(b);
  const double v_radial = target.vx_mps * cos_b + target.vy_mps * sin_b;
  const double v_perp = -target.vx_mps * sin_b + target.vy_mps * cos_b;
  const double ff = config.velocity_feedforward;
  VelocityCommand desired;
  desired.linear_mps =
      (ff * v_radial + config.linear_gain_per_s * (d - config.desired_distance_m)) *
      std::max(cos_b, 0.0);
  desired.linear_mps = std::min(desired.linear_mps, BrakingSpeed(d, config));
  desired.angular_radps =
      config.angular_gain_per_s * b +
      (ff * v_perp + previous_linear_mps * sin_b) / std::max(d, kMinTurnDistanceM);
  return desired;
}

}  // namespace

std::string_view FollowStateName(FollowState state) {
  switch (state) {
    case FollowState::kFollowing:
      return "following";
    case FollowState::kPredicting:
      return "predicting";
    case FollowState::kLost:
      return "lost";
    case FollowState::kStopped:
      return "stopped";
  }
  return "unknown";
}

core::Status FollowConfig::Validate() const {
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "desired_distance_m", desired_distance_m));
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("follow", "min_distance_m", min_distance_m));
  if (min_distance_m >= desired_distance_m) {
    return absl::InvalidArgumentError(absl::StrCat("follow min_distance_m (", min_distance_m,
                                                   ") must be below desired_distance_m (",
                                                   desired_distance_m, ")"));
  }
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "max_linear_mps", max_linear_mps));
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("follow", "max_reverse_mps", max_reverse_mps));
  if (max_reverse_mps > max_linear_mps) {
    return absl::InvalidArgumentError(absl::StrCat("follow max_reverse_mps (", max_reverse_mps,
                                                   ") exceeds max_linear_mps (", max_linear_mps,
                                                   ")"));
  }
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("follow", "max_linear_accel_mps2", max_linear_accel_mps2));
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "max_angular_radps", max_angular_radps));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("follow", "max_angular_accel_radps2", max_angular_accel_radps2));
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "linear_gain_per_s", linear_gain_per_s));
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "angular_gain_per_s", angular_gain_per_s));
  if (!(velocity_feedforward >= 0.0 && velocity_feedforward <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("follow velocity_feedforward must be in [0, 1], got ", velocity_feedforward));
  }
  if (!std::isfinite(min_score)) {
    return absl::InvalidArgumentError("follow min_score is not finite");
  }
  PMF_RETURN_IF_ERROR(core::CheckNonNegative("follow", "predict_for_s", predict_for_s));
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "forget_after_s", forget_after_s));
  if (forget_after_s < predict_for_s) {
    return absl::InvalidArgumentError(absl::StrCat("follow forget_after_s (", forget_after_s,
                                                   ") is shorter than predict_for_s (",
                                                   predict_for_s, ")"));
  }
  PMF_RETURN_IF_ERROR(core::CheckPositive("follow", "cycle_s", cycle_s));
  return filter.Validate();
}

core::StatusOr<std::unique_ptr<FollowController>> FollowController::Create(
    const FollowConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  return std::unique_ptr<FollowController>(new FollowController(config));
}

FollowController::FollowController(const FollowConfig& config)
    : config_(config), filter_(config.filter) {}

FollowOutput FollowController::Update(double time_s, const Odometry& odometry,
                                      std::optional<TargetObservation> observation) {
  if (!UsableTime(time_s)) return RejectTime(time_s);
  // The first frame has no interval: a zero step keeps the robot at rest.
  const double dt_s = last_time_s_ ? std::min(time_s - *last_time_s_, 2.0 * config_.cycle_s) : 0.0;
  last_time_s_ = time_s;

  FollowOutput output;
  const bool odometry_ok = IsFinite(odometry);
  if (!odometry_ok) {
    output.input_status =
        absl::InvalidArgumentError("follow odometry is not finite: observation dropped, braking");
  }
  filter_.Predict(time_s);
  const bool seen = odometry_ok && Observe(time_s, odometry, observation, &output);
  if (state_ != FollowState::kStopped) state_ = NextState(seen, time_s);
  ForgetIfStale(time_s);
  if (odometry_ok && filter_.initialised()) output.target = filter_.Estimate(odometry);

  ApplyLimits(odometry_ok ? Desired(output.target) : VelocityCommand{}, dt_s);
  output.state = state_;
  output.target_seen = seen;
  output.command = command_;
  if (last_seen_s_) output.time_since_seen_s = time_s - *last_seen_s_;
  return output;
}

void FollowController::Stop() { state_ = FollowState::kStopped; }

void FollowController::Reset() {
  filter_.Reset();
  last_seen_s_.reset();
  state_ = FollowState::kLost;
}

bool FollowController::UsableTime(double time_s) const {
  return std::isfinite(time_s) && (!last_time_s_ || time_s >= *last_time_s_);
}

FollowOutput FollowController::RejectTime(double time_s) {
  FollowOutput output;
  output.input_status = absl::InvalidArgumentError(
      absl::StrCat("follow time ", time_s, " s is not finite or before the previous frame's (",
                   last_time_s_.value_or(0.0), " s): frame rejected, braking"));
  ApplyLimits(VelocityCommand{}, config_.cycle_s);
  output.state = state_;
  output.command = command_;
  if (last_seen_s_ && last_time_s_) output.time_since_seen_s = *last_time_s_ - *last_seen_s_;
  return output;
}

bool FollowController::Observe(double time_s, const Odometry& odometry,
                               const std::optional<TargetObservation>& observation,
                               FollowOutput* output) {
  if (!observation) return false;
  if (!IsFinite(*observation)) {
    output->input_status = absl::InvalidArgumentError("follow observation is not finite: dropped");
    return false;
  }
  output->score = observation->score;
  if (observation->score < config_.min_score) return false;
  const UpdateResult result = filter_.Update(time_s, odometry, observation->x_m, observation->y_m);
  const bool seen = result == UpdateResult::kInitialised || result == UpdateResult::kAccepted ||
                    result == UpdateResult::kReinitialised;
  if (seen) last_seen_s_ = time_s;
  return seen;
}

FollowState FollowController::NextState(bool seen, double time_s) const {
  if (seen) return FollowState::kFollowing;
  if (last_seen_s_ && filter_.initialised() && time_s - *last_seen_s_ < config_.predict_for_s) {
    return FollowState::kPredicting;
  }
  return FollowState::kLost;
}

void FollowController::ForgetIfStale(double time_s) {
  if (last_seen_s_ && time_s - *last_seen_s_ >= config_.forget_after_s) filter_.Reset();
}

VelocityCommand FollowController::Desired(const std::optional<TargetEstimate>& target) const {
  const bool pursuing = state_ == FollowState::kFollowing || state_ == FollowState::kPredicting;
  if (!pursuing || !target) return VelocityCommand{};
  return Pursue(*target, command_.linear_mps, config_);
}

void FollowController::ApplyLimits(const VelocityCommand& desired, double dt_s) {
  // Clamp to the speed range first: the previous command is inside it, so
  // the step toward a target inside it stays inside it too.
  const double linear = std::isfinite(desired.linear_mps) ? desired.linear_mps : 0.0;
  const double angular = std::isfinite(desired.angular_radps) ? desired.angular_radps : 0.0;
  const double linear_target = std::clamp(linear, -config_.max_reverse_mps, config_.max_linear_mps);
  const double angular_target =
      std::clamp(angular, -config_.max_angular_radps, config_.max_angular_radps);
  command_.linear_mps =
      StepToward(command_.linear_mps, linear_target, config_.max_linear_accel_mps2 * dt_s);
  command_.angular_radps =
      StepToward(command_.angular_radps, angular_target, config_.max_angular_accel_radps2 * dt_s);
}

}  // namespace pmf::follow
