#include "kalman.h"

#include <Eigen/LU>

namespace pmf::tracking::internal {

void InitState(const Position& position, double measurement_std_m, double velocity_std_mps,
               StateVector* state, StateCovariance* covariance) {
  *state << position.x(), position.y(), 0.0, 0.0;
  const double r = measurement_std_m * measurement_std_m;
  const double v = velocity_std_mps * velocity_std_mps;
  covariance->setZero();
  covariance->diagonal() << r, r, v, v;
}

void Predict(double dt_s, double accel_std, StateVector* state, StateCovariance* covariance) {
  if (!(dt_s > 0.0)) return;
  StateCovariance f = StateCovariance::Identity();
  f(0, 2) = dt_s;
  f(1, 3) = dt_s;
  // Q = q G G', G = [dt^2/2, dt]' per axis (Bar-Shalom, "Estimation with
  // applications to tracking and navigation", 6.3.3): the acceleration is
  // constant within a step and white between steps.
  const double q = accel_std * accel_std;
  const double dt2 = dt_s * dt_s;
  const double qpp = q * dt2 * dt2 / 4.0;
  const double qpv = q * dt2 * dt_s / 2.0;
  const double qvv = q * dt2;
  StateCovariance process = StateCovariance::Zero();
  process(0, 0) = process(1, 1) = qpp;
  process(0, 2) = process(2, 0) = process(1, 3) = process(3, 1) = qpv;
  process(2, 2) = process(3, 3) = qvv;
  *state = f * *state;
  *covariance = f * *covariance * f.transpose() + process;
}

void Correct(const Position& measured, double measurement_std_m, StateVector* state,
             StateCovariance* covariance) {
  const PositionCovariance r =
      PositionCovariance::Identity() * (measurement_std_m * measurement_std_m);
  const StateCovariance p = *covariance;
  // H = [I 0], so H P H' and P H' are blocks of P.
  const PositionCovariance s = p.topLeftCorner<2, 2>() + r;
  const Eigen::Matrix<double, 4, 2> gain = p.leftCols<2>() * s.inverse();
  *state += gain * (measured - state->head<2>());
  // Joseph form (I - K H) P (I - K H)' + K R K': stays symmetric and
  // positive definite under rounding, unlike (I - K H) P.
  StateCovariance i_kh = StateCovariance::Identity();
  i_kh.leftCols<2>() -= gain;
  *covariance = i_kh * p * i_kh.transpose() + gain * r * gain.transpose();
}

ExpectedPosition Expect(const StateVector& state, const StateCovariance& covariance,
                        double measurement_std_m) {
  ExpectedPosition expected;
  expected.mean = state.head<2>();
  const PositionCovariance s =
      covariance.topLeftCorner<2, 2>() +
      PositionCovariance::Identity() * (measurement_std_m * measurement_std_m);
  expected.s_inverse = s.inverse();
  return expected;
}

}  // namespace pmf::tracking::internal
