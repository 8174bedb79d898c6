// The follow target's Kalman filter (paper 000 section 2.1.3): variance
// grows when predicting and shrinks when measuring, the robot's own motion is
// compensated with odometry, a walker's velocity is learned, and the gate
// rejects a jump no walker makes.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "pmf/follow/target_filter.h"

namespace pmf::follow {
namespace {

// A robot-frame measurement of an odometry-frame point seen from `pose`.
FloorPoint SeenFrom(const Odometry& pose, const FloorPoint& odom) {
  return OdometryToRobot(pose, odom);
}

// A filter fed `frames` exact measurements of a target standing at `odom`
// by a robot at rest at the origin, one per 100 ms from t = 0.
TargetFilter Settled(const FloorPoint& odom, int frames) {
  TargetFilter filter;
  for (int f = 0; f < frames; ++f) {
    filter.Update(/*time_s=*/0.1 * f, Odometry{}, odom.x(), odom.y());
  }
  return filter;
}

double PositionVariance(const TargetFilter& filter) {
  return filter.covariance().topLeftCorner<2, 2>().trace();
}

TEST(FrameTest, RobotToOdometryAndBack) {
  const Odometry pose{/*x_m=*/1.0, /*y_m=*/2.0, /*theta_rad=*/std::numbers::pi / 2};
  // Facing +y from (1, 2): 1 m ahead is (1, 3), 1 m to the left is (0, 2).
  const FloorPoint ahead = RobotToOdometry(pose, FloorPoint(1.0, 0.0));
  const FloorPoint left = RobotToOdometry(pose, FloorPoint(0.0, 1.0));
  EXPECT_NEAR(ahead.x(), 1.0, 1e-12);
  EXPECT_NEAR(ahead.y(), 3.0, 1e-12);
  EXPECT_NEAR(left.x(), 0.0, 1e-12);
  EXPECT_NEAR(left.y(), 2.0, 1e-12);
  const FloorPoint back = OdometryToRobot(pose, ahead);
  EXPECT_NEAR(back.x(), 1.0, 1e-12);
  EXPECT_NEAR(back.y(), 0.0, 1e-12);
}

TEST(TargetFilterTest, FirstMeasurementInitialises) {
  TargetFilter filter;
  EXPECT_FALSE(filter.initialised());
  EXPECT_EQ(filter.Update(/*time_s=*/5.0, Odometry{}, /*x_robot_m=*/2.0, /*y_robot_m=*/0.5),
            UpdateResult::kInitialised);
  ASSERT_TRUE(filter.initialised());
  const TargetEstimate estimate = filter.Estimate(Odometry{});
  EXPECT_DOUBLE_EQ(estimate.x_m, 2.0);
  EXPECT_DOUBLE_EQ(estimate.y_m, 0.5);
  EXPECT_DOUBLE_EQ(estimate.vx_mps, 0.0);
  // Position std of the first sighting = the measurement noise (0.15 m).
  EXPECT_NEAR(estimate.position_std_m, TargetFilterConfig{}.measurement_noise_m, 1e-12);
  EXPECT_NEAR(estimate.distance_m(), std::hypot(2.0, 0.5), 1e-12);
  EXPECT_NEAR(estimate.bearing_rad(), std::atan2(0.5, 2.0), 1e-12);
}

TEST(TargetFilterTest, PredictGrowsPositionVariance) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/10);
  const double before = PositionVariance(filter);
  filter.Predict(/*time_s=*/1.4);  // 0.5 s after the last measurement
  const double after_half = PositionVariance(filter);
  filter.Predict(/*time_s=*/2.9);  // 2 s after
  EXPECT_GT(after_half, before);
  EXPECT_GT(PositionVariance(filter), after_half);
  // Predicting to the same time or back in time changes nothing.
  const double now = PositionVariance(filter);
  filter.Predict(/*time_s=*/2.9);
  filter.Predict(/*time_s=*/1.0);
  EXPECT_EQ(PositionVariance(filter), now);
  EXPECT_EQ(filter.time_s(), 2.9);
}

TEST(TargetFilterTest, UpdateShrinksPositionVariance) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/2);
  filter.Predict(/*time_s=*/1.0);
  const double predicted = PositionVariance(filter);
  EXPECT_EQ(filter.Update(/*time_s=*/1.0, Odometry{}, 2.0, 0.0), UpdateResult::kAccepted);
  EXPECT_LT(PositionVariance(filter), predicted);
  // The Joseph-form update keeps it positive definite.
  EXPECT_GT((filter.covariance().topLeftCorner<2, 2>().determinant()), 0.0);
}

TEST(TargetFilterTest, StandingTargetStaysStillWhileRobotDrivesAndTurns) {
  // The robot drives an arc at 0.5 m/s, 0.3 rad/s for 6 s, 10 Hz, measuring a
  // person standing at (4, 1) in the odometry frame, noise-free.
  const FloorPoint person(4.0, 1.0);
  TargetFilter compensated;
  TargetFilter uncompensated;  // told the robot never moved
  Odometry pose;
  for (int f = 0; f <= 60; ++f) {
    const double t = 0.1 * f;
    pose.theta_rad = 0.3 * t;
    // Exact arc of radius v / w = 0.5 / 0.3 m from the origin facing +x.
    pose.x_m = (0.5 / 0.3) * std::sin(pose.theta_rad);
    pose.y_m = (0.5 / 0.3) * (1.0 - std::cos(pose.theta_rad));
    const FloorPoint seen = SeenFrom(pose, person);
    ASSERT_NE(compensated.Update(t, pose, seen.x(), seen.y()), UpdateResult::kGated) << t;
    uncompensated.Update(t, Odometry{}, seen.x(), seen.y());
  }
  // In the odometry frame the person has not moved (tolerance 1 mm, 1 mm/s).
  EXPECT_NEAR(compensated.state()[0], person.x(), 1e-3);
  EXPECT_NEAR(compensated.state()[1], person.y(), 1e-3);
  EXPECT_NEAR(compensated.state()[2], 0.0, 1e-3);
  EXPECT_NEAR(compensated.state()[3], 0.0, 1e-3);
  // In the robot frame: where the robot sees them, and still over the floor.
  const TargetEstimate estimate = compensated.Estimate(pose);
  const FloorPoint truth = SeenFrom(pose, person);
  EXPECT_NEAR(estimate.x_m, truth.x(), 1e-3);
  EXPECT_NEAR(estimate.y_m, truth.y(), 1e-3);
  EXPECT_NEAR(std::hypot(estimate.vx_mps, estimate.vy_mps), 0.0, 1e-3);
  // Without odometry the same measurements look like a person walking at
  // about the robot's speed: what the compensation removes.
  EXPECT_GT((uncompensated.state().tail<2>().norm()), 0.3);
}

TEST(TargetFilterTest, WalkerVelocityIsLearnedAndRotatedIntoTheRobotFrame) {
  // A person walking +y at 0.5 m/s in the odometry frame; the robot stands
  // facing +y (theta = pi/2), so in its frame the walker goes straight ahead.
  const Odometry pose{/*x_m=*/0.0, /*y_m=*/0.0, /*theta_rad=*/std::numbers::pi / 2};
  TargetFilter filter;
  for (int f = 0; f <= 50; ++f) {
    const double t = 0.1 * f;
    const FloorPoint seen = SeenFrom(pose, FloorPoint(0.0, 1.5 + 0.5 * t));
    filter.Update(t, pose, seen.x(), seen.y());
  }
  EXPECT_NEAR(filter.state()[3], 0.5, 0.01);  // [m/s] odometry +y
  const TargetEstimate estimate = filter.Estimate(pose);
  EXPECT_NEAR(estimate.vx_mps, 0.5, 0.01);  // [m/s] robot forward
  EXPECT_NEAR(estimate.vy_mps, 0.0, 0.01);
  EXPECT_NEAR(estimate.x_m, 1.5 + 0.5 * 5.0, 0.01);
}

TEST(TargetFilterTest, GateRejectsFiveMetreJump) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/20);  // last at t = 1.9 s
  const TargetFilter::StateVector before = filter.state();
  // 100 ms later the target is reported 5 m to the side: no walker does that.
  EXPECT_EQ(filter.Update(/*time_s=*/2.0, Odometry{}, 2.0, 5.0), UpdateResult::kGated);
  EXPECT_EQ(filter.gated_in_a_row(), 1);
  EXPECT_NEAR((filter.state().head<2>() - before.head<2>()).norm(), 0.0, 1e-9);
  // The true target comes back: accepted, and the count of jumps restarts.
  EXPECT_EQ(filter.Update(/*time_s=*/2.1, Odometry{}, 2.0, 0.0), UpdateResult::kAccepted);
  EXPECT_EQ(filter.gated_in_a_row(), 0);
}

TEST(TargetFilterTest, ConsistentJumpsReinitialise) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/20);
  // The identifier insists the target is at (2, 5): after
  // reinitialise_after_gated (3) rejections the filter restarts there.
  EXPECT_EQ(filter.Update(2.0, Odometry{}, 2.0, 5.0), UpdateResult::kGated);
  EXPECT_EQ(filter.Update(2.1, Odometry{}, 2.0, 5.0), UpdateResult::kGated);
  EXPECT_EQ(filter.Update(2.2, Odometry{}, 2.0, 5.0), UpdateResult::kReinitialised);
  EXPECT_NEAR(filter.Estimate(Odometry{}).y_m, 5.0, 1e-12);
}

TEST(TargetFilterTest, LongCoastWidensTheGate) {
  // After 10 s unseen the prediction is uncertain enough that a target
  // reappearing 3 m away is plausible again.
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/20);
  EXPECT_EQ(filter.Update(/*time_s=*/11.9, Odometry{}, 2.0, 3.0), UpdateResult::kAccepted);
}

TEST(TargetFilterTest, InvalidInputsAreIgnored) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/5);  // last at t = 0.4 s
  const TargetFilter::StateVector before = filter.state();
  EXPECT_EQ(filter.Update(NAN, Odometry{}, 2.0, 0.0), UpdateResult::kInvalid);
  EXPECT_EQ(filter.Update(1.0, Odometry{NAN, 0.0, 0.0}, 2.0, 0.0), UpdateResult::kInvalid);
  EXPECT_EQ(filter.Update(1.0, Odometry{}, INFINITY, 0.0), UpdateResult::kInvalid);
  EXPECT_EQ(filter.Update(/*time_s=*/0.2, Odometry{}, 2.0, 0.0), UpdateResult::kInvalid);
  filter.Predict(NAN);
  EXPECT_EQ(filter.state(), before);
  EXPECT_EQ(filter.time_s(), 0.4);
}

TEST(TargetFilterTest, ResetForgets) {
  TargetFilter filter = Settled(FloorPoint(2.0, 0.0), /*frames=*/5);
  filter.Reset();
  EXPECT_FALSE(filter.initialised());
  EXPECT_EQ(filter.Update(/*time_s=*/0.0, Odometry{}, 3.0, 0.0), UpdateResult::kInitialised);
}

TEST(TargetFilterConfigTest, ValidatesEachField) {
  EXPECT_TRUE(TargetFilterConfig{}.Validate().ok());
  TargetFilterConfig config;
  config.measurement_noise_m = 0.0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.process_noise_accel_mps2 = -1.0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.gate_mahalanobis_sq = NAN;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.reinitialise_after_gated = 0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.initial_velocity_std_mps = INFINITY;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::follow
