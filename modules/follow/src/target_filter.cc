#include "pmf/follow/target_filter.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/LU>

#include "absl/strings/str_cat.h"
#include "pmf/core/config_checks.h"

namespace pmf::follow {
namespace {

using PositionCovariance = Eigen::Matrix2d;
using StateVector = TargetFilter::StateVector;
using StateCovariance = TargetFilter::StateCovariance;
using Gain = Eigen::Matrix<double, 4, 2>;

Eigen::Matrix2d Rotation(double theta_rad) {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

// x' = F x, P' = F P F' + Q over dt_s > 0, Q of the discrete white-noise
// acceleration model: Q = q G G', G = [dt^2/2, dt]' per axis (Bar-Shalom,
// "Estimation with applications to tracking and navigation", 6.3.3).
void TimeUpdate(double dt_s, double accel_std, StateVector* state, StateCovariance* covariance) {
  StateCovariance f = StateCovariance::Identity();
  f(0, 2) = f(1, 3) = dt_s;
  const double q = accel_std * accel_std;
  const double dt2 = dt_s * dt_s;
  StateCovariance process = StateCovariance::Zero();
  process(0, 0) = process(1, 1) = q * dt2 * dt2 / 4.0;
  process(0, 2) = process(2, 0) = process(1, 3) = process(3, 1) = q * dt2 * dt_s / 2.0;
  process(2, 2) = process(3, 3) = q * dt2;
  *state = f * *state;
  *covariance = f * *covariance * f.transpose() + process;
}

// S = H P H' + R with H = [I 0]: the top-left block of P plus the
// measurement noise. R is isotropic, so it is the same in the robot and the
// odometry frame (a rotation leaves sigma^2 I unchanged).
PositionCovariance Innovation(const StateCovariance& covariance, double measurement_std_m) {
  return covariance.topLeftCorner<2, 2>() +
         PositionCovariance::Identity() * (measurement_std_m * measurement_std_m);
}

}  // namespace

bool IsFinite(const Odometry& odometry) {
  return std::isfinite(odometry.x_m) && std::isfinite(odometry.y_m) &&
         std::isfinite(odometry.theta_rad);
}

FloorPoint RobotToOdometry(const Odometry& odometry, const FloorPoint& robot) {
  return Rotation(odometry.theta_rad) * robot + FloorPoint(odometry.x_m, odometry.y_m);
}

FloorPoint OdometryToRobot(const Odometry& odometry, const FloorPoint& odom) {
  return Rotation(-odometry.theta_rad) * (odom - FloorPoint(odometry.x_m, odometry.y_m));
}

core::Status TargetFilterConfig::Validate() const {
  if (!(std::isfinite(process_noise_accel_mps2) && process_noise_accel_mps2 >= 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "target filter process_noise_accel_mps2 must be >= 0, got ", process_noise_accel_mps2));
  }
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("target filter", "measurement_noise_m", measurement_noise_m));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("target filter", "initial_velocity_std_mps", initial_velocity_std_mps));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("target filter", "gate_mahalanobis_sq", gate_mahalanobis_sq));
  if (reinitialise_after_gated < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "target filter reinitialise_after_gated must be >= 1, got ", reinitialise_after_gated));
  }
  return absl::OkStatus();
}

double TargetEstimate::distance_m() const { return std::hypot(x_m, y_m); }

double TargetEstimate::bearing_rad() const { return std::atan2(y_m, x_m); }

TargetFilter::TargetFilter(TargetFilterConfig config) : config_(std::move(config)) {}

void TargetFilter::Reset() {
  initialised_ = false;
  time_s_ = 0.0;
  gated_in_a_row_ = 0;
  state_.setZero();
  covariance_.setIdentity();
}

void TargetFilter::Predict(double time_s) {
  if (!initialised_ || !std::isfinite(time_s) || !(time_s > time_s_)) return;
  TimeUpdate(time_s - time_s_, config_.process_noise_accel_mps2, &state_, &covariance_);
  time_s_ = time_s;
}

UpdateResult TargetFilter::Update(double time_s, const Odometry& odometry, double x_robot_m,
                                  double y_robot_m) {
  if (!std::isfinite(time_s) || !IsFinite(odometry) || !std::isfinite(x_robot_m) ||
      !std::isfinite(y_robot_m) || (initialised_ && time_s < time_s_)) {
    return UpdateResult::kInvalid;
  }
  const FloorPoint odom = RobotToOdometry(odometry, FloorPoint(x_robot_m, y_robot_m));
  if (!initialised_) {
    Initialise(time_s, odom);
    return UpdateResult::kInitialised;
  }
  Predict(time_s);
  if (GateDistanceSquared(odom) <= config_.gate_mahalanobis_sq) {
    Correct(odom);
    gated_in_a_row_ = 0;
    return UpdateResult::kAccepted;
  }
  if (++gated_in_a_row_ < config_.reinitialise_after_gated) return UpdateResult::kGated;
  Initialise(time_s, odom);
  return UpdateResult::kReinitialised;
}

TargetEstimate TargetFilter::Estimate(const Odometry& odometry) const {
  TargetEstimate estimate;
  if (!initialised_) return estimate;
  const FloorPoint position = OdometryToRobot(odometry, state_.head<2>());
  const FloorPoint velocity = Rotation(-odometry.theta_rad) * state_.tail<2>();
  estimate.x_m = position.x();
  estimate.y_m = position.y();
  estimate.vx_mps = velocity.x();
  estimate.vy_mps = velocity.y();
  // Largest eigenvalue of the symmetric 2x2 [a b; b c]; rotation-invariant,
  // so the same in either frame.
  const double a = covariance_(0, 0), b = covariance_(0, 1), c = covariance_(1, 1);
  const double largest = 0.5 * (a + c) + std::hypot(0.5 * (a - c), b);
  estimate.position_std_m = std::sqrt(std::max(largest, 0.0));
  return estimate;
}

void TargetFilter::Initialise(double time_s, const FloorPoint& odom) {
  initialised_ = true;
  time_s_ = time_s;
  gated_in_a_row_ = 0;
  state_ << odom.x(), odom.y(), 0.0, 0.0;
  const double r = config_.measurement_noise_m * config_.measurement_noise_m;
  const double v = config_.initial_velocity_std_mps * config_.initial_velocity_std_mps;
  covariance_.setZero();
  covariance_.diagonal() << r, r, v, v;
}

double TargetFilter::GateDistanceSquared(const FloorPoint& odom) const {
  const FloorPoint d = odom - state_.head<2>();
  return d.dot(Innovation(covariance_, config_.measurement_noise_m).inverse() * d);
}

void TargetFilter::Correct(const FloorPoint& odom) {
  const double r_var = config_.measurement_noise_m * config_.measurement_noise_m;
  const PositionCovariance r = PositionCovariance::Identity() * r_var;
  const StateCovariance p = covariance_;
  // H = [I 0], so P H' is the left two columns of P.
  const Gain gain = p.leftCols<2>() * Innovation(p, config_.measurement_noise_m).inverse();
  state_ += gain * (odom - state_.head<2>());
  // Joseph form (I - K H) P (I - K H)' + K R K': stays symmetric and positive
  // definite under rounding, unlike (I - K H) P.
  StateCovariance i_kh = StateCovariance::Identity();
  i_kh.leftCols<2>() -= gain;
  covariance_ = i_kh * p * i_kh.transpose() + gain * r * gain.transpose();
}

}  // namespace pmf::follow
