// The follow target's filtered floor position (paper 000 section 2.1.3,
// reference.md 3.9): a constant-velocity Kalman filter of [X, Y, VX, VY] kept
// in the robot's ODOMETRY frame. The paper keeps its EKF state in the robot's
// local frame and moves it from the previous to the current robot pose with
// odometry in every prediction; keeping the state in the odometry frame is
// the same compensation done once per measurement instead (and it is linear,
// so a plain Kalman filter is exact): the robot's own motion never looks like
// target motion, and a standing person stays still in the estimate while the
// robot drives or turns. Odometry drift is not modelled: over a following
// run of seconds the paper, too, neglects it (section 2.2, local map).
//
// Measurements come in the robot frame (x forward, y left, [m]) with the
// odometry pose at which they were taken; estimates go back out in the robot
// frame of a given pose. The height Z of the paper's state is left out: the
// controller only needs the floor position.
//
// Time comes from the caller ([s], any epoch, non-decreasing), so a replay
// gives the same estimates every time. Not thread-safe.
#pragma once

#include <Eigen/Core>

#include "pmf/core/status.h"

namespace pmf::follow {

// The robot's pose in its odometry frame: position [m] and heading [rad],
// counter-clockwise from the odometry x axis.
struct Odometry {
  double x_m = 0, y_m = 0, theta_rad = 0;
};

using FloorPoint = Eigen::Vector2d;  // [m] a point on the floor

bool IsFinite(const Odometry& odometry);
// A robot-frame point in the odometry frame, and back.
FloorPoint RobotToOdometry(const Odometry& odometry, const FloorPoint& robot);
FloorPoint OdometryToRobot(const Odometry& odometry, const FloorPoint& odom);

struct TargetFilterConfig {
  // [m/s^2] std of the target's acceleration, constant within a step and
  // white between steps (discrete white-noise acceleration model). A walker
  // at the paper's following speeds (about 0.3 m/s, section 4.3; up to
  // 0.6 m/s) rounding a corner in ~1.5 s accelerates by ~0.3-0.5 m/s^2.
  // Larger values follow turns sooner but pass more noise into the velocity,
  // which the controller feeds forward and extrapolates through occlusions:
  // in tests/follow/closed_loop_test.cc at the paper's 500 ms cycle, over 50
  // noise seeds, 1 m/s^2 (with 0.1 m below) drifted out of view during the
  // 2 s occlusion in some runs, 0.5 m/s^2 in none.
  double process_noise_accel_mps2 = 0.5;
  // [m] std of a measured floor position. Stereo depth of a 12 cm baseline
  // (paper section 2.2) is good to a few cm at 1-2 m; what dominates is where
  // on the body the position is taken (torso sway, swinging arms, the depth
  // blob's edges), about 10-15 cm. The upper end smooths the velocity.
  double measurement_noise_m = 0.15;
  // [m/s] std of the velocity at the first sighting: unknown, so as wide as a
  // brisk walk (~1 m/s); the next measurements set it.
  double initial_velocity_std_mps = 1.0;
  // Squared Mahalanobis distance above which a measurement is rejected as an
  // implausible jump (a misidentified bystander, a depth blunder): 13.8 is the
  // 99.9 % point of chi-square with 2 degrees of freedom.
  double gate_mahalanobis_sq = 13.8;
  // After this many consecutive gated measurements the filter restarts at the
  // newest one: the identifier keeps saying "this is the target", so the
  // filter, not the identifier, has lost it (e.g. after a long coast).
  int reinitialise_after_gated = 3;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("process_noise_accel_mps2", process_noise_accel_mps2);
    f("measurement_noise_m", measurement_noise_m);
    f("initial_velocity_std_mps", initial_velocity_std_mps);
    f("gate_mahalanobis_sq", gate_mahalanobis_sq);
    f("reinitialise_after_gated", reinitialise_after_gated);
  }
  core::Status Validate() const;
};

// The estimate in the robot frame of one odometry pose.
struct TargetEstimate {
  double x_m = 0, y_m = 0;  // [m] position, robot frame (x forward, y left)
  // [m/s] the target's velocity over the floor (not relative to the robot),
  // in robot-frame axes.
  double vx_mps = 0, vy_mps = 0;
  // [m] std of the position along its least certain direction (square root
  // of the largest eigenvalue of the position covariance).
  double position_std_m = 0;

  double distance_m() const;   // [m] from the robot's origin
  double bearing_rad() const;  // [rad] counter-clockwise from x (left > 0)
};

enum class UpdateResult {
  kInitialised,    // first measurement (or after Reset): the filter starts here
  kAccepted,       // within the gate: corrected
  kGated,          // outside the gate: ignored
  kReinitialised,  // outside the gate reinitialise_after_gated times in a row: restarted
  kInvalid,        // non-finite input or a time before the filter's: ignored
};

// Constant-velocity Kalman filter of the target in the odometry frame. The
// config must be valid (FollowController::Create checks it).
class TargetFilter {
 public:
  using StateVector = Eigen::Vector4d;      // [X, Y, VX, VY] ([m], [m/s]) odometry frame
  using StateCovariance = Eigen::Matrix4d;  // of StateVector

  explicit TargetFilter(TargetFilterConfig config = {});

  // Forgets the target: the next Update initialises.
  void Reset();

  // Time update to `time_s` [s]. No-op before the first measurement, or when
  // time_s is not after the filter's time (or not finite).
  void Predict(double time_s);

  // Predicts to `time_s`, then corrects with a measurement (x_robot_m,
  // y_robot_m) [m] taken in the robot frame of `odometry`.
  UpdateResult Update(double time_s, const Odometry& odometry, double x_robot_m, double y_robot_m);

  bool initialised() const { return initialised_; }
  double time_s() const { return time_s_; }  // [s] of the state; 0 before the first measurement
  // Consecutive gated measurements so far (0 after an accepted one).
  int gated_in_a_row() const { return gated_in_a_row_; }

  // The state at time_s() in the robot frame of `odometry`. All zeros before
  // the first measurement (check initialised()).
  TargetEstimate Estimate(const Odometry& odometry) const;

  const StateVector& state() const { return state_; }                // odometry frame
  const StateCovariance& covariance() const { return covariance_; }  // odometry frame

 private:
  void Initialise(double time_s, const FloorPoint& odom);
  double GateDistanceSquared(const FloorPoint& odom) const;
  void Correct(const FloorPoint& odom);

  TargetFilterConfig config_;
  bool initialised_ = false;
  double time_s_ = 0.0;
  int gated_in_a_row_ = 0;
  StateVector state_ = StateVector::Zero();
  StateCovariance covariance_ = StateCovariance::Identity();
};

}  // namespace pmf::follow
