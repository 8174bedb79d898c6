// Constant-velocity Kalman filter on a map position (paper 001 section 4.5):
// state [x, y, vx, vy] ([m], [m/s]), no control input (u = 0: nothing is known
// of where people are going), discrete white-noise acceleration process noise
// and a position-only measurement.
#pragma once

#include <Eigen/Core>

namespace pmf::tracking::internal {

using StateVector = Eigen::Vector4d;
using StateCovariance = Eigen::Matrix4d;
using Position = Eigen::Vector2d;
using PositionCovariance = Eigen::Matrix2d;

// A filter at `position` with velocity 0: position variance from the
// measurement noise, velocity variance from `velocity_std_mps`.
void InitState(const Position& position, double measurement_std_m, double velocity_std_mps,
               StateVector* state, StateCovariance* covariance);

// Time update over `dt_s` [s] (>= 0): x' = F x, P' = F P F' + Q, with Q of
// the discrete white-noise acceleration model, std `accel_std` [m/s^2].
void Predict(double dt_s, double accel_std, StateVector* state, StateCovariance* covariance);

// Measurement update with a position of std `measurement_std_m` [m].
void Correct(const Position& measured, double measurement_std_m, StateVector* state,
             StateCovariance* covariance);

// Where a filter expects its next measurement: the predicted position and the
// inverse of the innovation covariance S = H P H' + R.
struct ExpectedPosition {
  Position mean = Position::Zero();
  PositionCovariance s_inverse = PositionCovariance::Identity();
};
ExpectedPosition Expect(const StateVector& state, const StateCovariance& covariance,
                        double measurement_std_m);

// Squared Mahalanobis distance of `measured` under `expected`.
inline double MahalanobisSquared(const ExpectedPosition& expected, const Position& measured) {
  const Position d = measured - expected.mean;
  return d.dot(expected.s_inverse * d);
}

}  // namespace pmf::tracking::internal
