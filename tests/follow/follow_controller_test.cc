// The follow controller on hand-built frames: speed and acceleration limits
// on a step, the states FOLLOWING -> PREDICTING -> LOST -> FOLLOWING, Stop
// and Reset, no backing away from a close target by default, and bad input.
#include <cmath>
#include <memory>
#include <optional>

#include <gtest/gtest.h>

#include "pmf/follow/follow_controller.h"

namespace pmf::follow {
namespace {

constexpr double kEpsilon = 1e-9;  // rounding slack on the limits

std::unique_ptr<FollowController> Make(const FollowConfig& config = {}) {
  auto controller = FollowController::Create(config);
  EXPECT_TRUE(controller.ok()) << controller.status();
  return std::move(controller).value();
}

TargetObservation Target(double x_m, double y_m, double score = 2.0) {
  return TargetObservation{x_m, y_m, score};
}

// Feeds the same observation (or none) from a robot at rest at the origin
// every dt_s from t0_s while t < t1_s; returns the last output.
FollowOutput Feed(FollowController& controller, double t0_s, double t1_s, double dt_s,
                  std::optional<TargetObservation> observation) {
  FollowOutput out;
  for (int f = 0; t0_s + f * dt_s < t1_s - 1e-9; ++f) {
    out = controller.Update(t0_s + f * dt_s, {}, observation);
  }
  return out;
}

TEST(FollowStateNameTest, NamesEveryState) {
  EXPECT_EQ(FollowStateName(FollowState::kFollowing), "following");
  EXPECT_EQ(FollowStateName(FollowState::kPredicting), "predicting");
  EXPECT_EQ(FollowStateName(FollowState::kLost), "lost");
  EXPECT_EQ(FollowStateName(FollowState::kStopped), "stopped");
}

TEST(FollowConfigTest, CreateRejectsInvalidConfigs) {
  EXPECT_TRUE(FollowController::Create(FollowConfig{}).ok());
  FollowConfig config;
  config.max_linear_mps = 0.0;
  EXPECT_EQ(FollowController::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.max_reverse_mps = 1.0;  // above max_linear_mps
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.max_angular_accel_radps2 = NAN;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.forget_after_s = 1.0;  // shorter than predict_for_s
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.velocity_feedforward = 1.5;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.filter.measurement_noise_m = -0.1;
  EXPECT_FALSE(config.Validate().ok());
}

TEST(FollowControllerTest, FirstUpdateStaysAtRest) {
  auto controller = Make();
  const FollowOutput out = controller->Update(/*time_s=*/0.0, {}, Target(4.0, 1.0));
  EXPECT_EQ(out.state, FollowState::kFollowing);
  EXPECT_TRUE(out.target_seen);
  ASSERT_TRUE(out.target.has_value());
  EXPECT_NEAR(out.target->x_m, 4.0, 1e-12);
  EXPECT_EQ(out.command.linear_mps, 0.0);
  EXPECT_EQ(out.command.angular_radps, 0.0);
  EXPECT_TRUE(out.input_status.ok());
}

TEST(FollowControllerTest, StepTowardFarTargetRespectsLimits) {
  // A target 4 m ahead and 45 degrees left: both commands want more than
  // the limits allow. 10 Hz for 5 s from rest.
  const FollowConfig config;
  auto controller = Make(config);
  VelocityCommand previous;
  double max_linear = 0.0, max_angular = 0.0;
  for (int f = 0; f < 50; ++f) {
    const FollowOutput out = controller->Update(0.1 * f, {}, Target(3.0, 3.0));
    const VelocityCommand& c = out.command;
    EXPECT_LE(std::fabs(c.linear_mps - previous.linear_mps),
              config.max_linear_accel_mps2 * 0.1 + kEpsilon)
        << f;
    EXPECT_LE(std::fabs(c.angular_radps - previous.angular_radps),
              config.max_angular_accel_radps2 * 0.1 + kEpsilon)
        << f;
    EXPECT_LE(c.linear_mps, config.max_linear_mps + kEpsilon);
    EXPECT_LE(std::fabs(c.angular_radps), config.max_angular_radps + kEpsilon);
    EXPECT_GE(c.linear_mps, 0.0);
    max_linear = std::max(max_linear, c.linear_mps);
    max_angular = std::max(max_angular, c.angular_radps);
    previous = c;
  }
  // The robot did not move (fixed odometry), so the error stayed: both
  // commands reached their limits and turned left.
  EXPECT_NEAR(max_linear, config.max_linear_mps, 1e-9);
  EXPECT_NEAR(max_angular, config.max_angular_radps, 1e-9);
}

TEST(FollowControllerTest, LongGapDoesNotUnlockABigStep) {
  const FollowConfig config;
  auto controller = Make(config);
  controller->Update(/*time_s=*/0.0, {}, Target(5.0, 0.0));
  // 10 s later: the step is capped at 2 cycle_s of acceleration.
  const FollowOutput out = controller->Update(/*time_s=*/10.0, {}, Target(5.0, 0.0));
  EXPECT_NEAR(out.command.linear_mps, config.max_linear_accel_mps2 * 2.0 * config.cycle_s, 1e-9);
}

TEST(FollowControllerTest, StandsAtTheDesiredDistance) {
  auto controller = Make();
  const FollowOutput out = Feed(*controller, 0.0, 3.0, 0.1, Target(1.2, 0.0));
  EXPECT_NEAR(out.command.linear_mps, 0.0, 1e-6);
  EXPECT_NEAR(out.command.angular_radps, 0.0, 1e-6);
}

TEST(FollowControllerTest, StatesFollowPredictLoseAndResume) {
  const FollowConfig config;  // predict_for_s = 3 s
  auto controller = Make(config);
  // Seen at 2 m for 2 s: FOLLOWING and driving forward.
  FollowOutput out = Feed(*controller, 0.0, 2.0, 0.1, Target(2.0, 0.0));
  EXPECT_EQ(out.state, FollowState::kFollowing);
  EXPECT_GT(out.command.linear_mps, 0.1);
  const double last_seen = 1.9;
  // Unseen: PREDICTING while under predict_for_s since the last sighting,
  // still driving toward the predicted position.
  out = controller->Update(2.0, {}, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kPredicting);
  EXPECT_FALSE(out.target_seen);
  EXPECT_GT(out.command.linear_mps, 0.1);
  EXPECT_NEAR(out.time_since_seen_s, 2.0 - last_seen, 1e-9);
  out = Feed(*controller, 2.1, last_seen + config.predict_for_s - 0.05, 0.1, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kPredicting);
  // LOST from predict_for_s on: braking within the limits down to zero.
  out = controller->Update(last_seen + config.predict_for_s + 0.05, {}, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kLost);
  double previous = out.command.linear_mps;
  for (int f = 1; f <= 30; ++f) {
    out = controller->Update(last_seen + config.predict_for_s + 0.05 + 0.1 * f, {}, std::nullopt);
    EXPECT_EQ(out.state, FollowState::kLost);
    EXPECT_LE(previous - out.command.linear_mps, config.max_linear_accel_mps2 * 0.1 + kEpsilon);
    previous = out.command.linear_mps;
  }
  EXPECT_EQ(out.command.linear_mps, 0.0);
  EXPECT_EQ(out.command.angular_radps, 0.0);
  ASSERT_TRUE(out.target.has_value());  // still remembered (forget_after_s = 10 s)
  // Seen again: FOLLOWING.
  out = controller->Update(8.0, {}, Target(2.0, 0.0));
  EXPECT_EQ(out.state, FollowState::kFollowing);
  EXPECT_TRUE(out.target_seen);
}

TEST(FollowControllerTest, NeverSeenIsLostAndStill) {
  auto controller = Make();
  const FollowOutput out = Feed(*controller, 0.0, 1.0, 0.1, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kLost);
  EXPECT_FALSE(out.target.has_value());
  EXPECT_TRUE(std::isinf(out.time_since_seen_s));
  EXPECT_EQ(out.command.linear_mps, 0.0);
}

TEST(FollowControllerTest, LowScoreIsNotTheTarget) {
  auto controller = Make();
  const FollowOutput out = Feed(*controller, 0.0, 1.0, 0.1, Target(2.0, 0.0, /*score=*/0.6));
  EXPECT_EQ(out.state, FollowState::kLost);
  EXPECT_FALSE(out.target_seen);
  EXPECT_DOUBLE_EQ(out.score, 0.6);
  EXPECT_EQ(out.command.linear_mps, 0.0);
}

TEST(FollowControllerTest, ForgetsTheTargetAfterForgetAfterS) {
  FollowConfig config;
  config.forget_after_s = 5.0;
  auto controller = Make(config);
  controller->Update(0.0, {}, Target(2.0, 0.0));
  EXPECT_TRUE(controller->Update(4.9, {}, std::nullopt).target.has_value());
  EXPECT_FALSE(controller->Update(5.0, {}, std::nullopt).target.has_value());
  // The next sighting starts afresh, wherever it is.
  const FollowOutput out = controller->Update(5.1, {}, Target(3.0, -2.0));
  EXPECT_EQ(out.state, FollowState::kFollowing);
  EXPECT_NEAR(out.target->y_m, -2.0, 1e-12);
}

TEST(FollowControllerTest, StopBrakesWithinLimitsAndHoldsUntilReset) {
  const FollowConfig config;
  auto controller = Make(config);
  FollowOutput out = Feed(*controller, 0.0, 3.0, 0.1, Target(4.0, 0.0));
  ASSERT_GT(out.command.linear_mps, 0.5);
  controller->Stop();
  EXPECT_EQ(controller->state(), FollowState::kStopped);
  // Braking starts on the very next command, at the deceleration limit,
  // although the target is still seen.
  double previous = out.command.linear_mps;
  for (int f = 0; f < 30; ++f) {
    out = controller->Update(3.0 + 0.1 * f, {}, Target(4.0, 0.0));
    EXPECT_EQ(out.state, FollowState::kStopped);
    EXPECT_TRUE(out.target_seen);  // the filter keeps tracking for the display
    EXPECT_LT(out.command.linear_mps, previous + kEpsilon);
    EXPECT_LE(previous - out.command.linear_mps, config.max_linear_accel_mps2 * 0.1 + kEpsilon);
    previous = out.command.linear_mps;
  }
  EXPECT_EQ(out.command.linear_mps, 0.0);
  EXPECT_EQ(out.command.angular_radps, 0.0);
  // Reset: forgets the target, LOST until seen, then FOLLOWING again.
  controller->Reset();
  EXPECT_EQ(controller->state(), FollowState::kLost);
  out = controller->Update(6.0, {}, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kLost);
  EXPECT_FALSE(out.target.has_value());
  out = controller->Update(6.1, {}, Target(4.0, 0.0));
  EXPECT_EQ(out.state, FollowState::kFollowing);
  EXPECT_NEAR(out.command.linear_mps, config.max_linear_accel_mps2 * 0.1, 1e-9);
}

TEST(FollowControllerTest, ResetWhileMovingStillRamps) {
  const FollowConfig config;
  auto controller = Make(config);
  FollowOutput out = Feed(*controller, 0.0, 3.0, 0.1, Target(4.0, 0.0));
  const double moving = out.command.linear_mps;
  controller->Reset();
  // Forgotten target, but the speed comes down one step at a time.
  out = controller->Update(3.0, {}, std::nullopt);
  EXPECT_EQ(out.state, FollowState::kLost);
  EXPECT_NEAR(out.command.linear_mps, moving - config.max_linear_accel_mps2 * 0.1, 1e-9);
}

TEST(FollowControllerTest, DoesNotReverseAwayFromACloseTargetByDefault) {
  auto controller = Make();
  FollowOutput out = Feed(*controller, 0.0, 2.0, 0.1, Target(0.6, 0.3));
  EXPECT_EQ(out.command.linear_mps, 0.0);
  EXPECT_GT(out.command.angular_radps, 0.0);  // still turns toward them
  // With max_reverse_mps set, it backs off slowly.
  FollowConfig config;
  config.max_reverse_mps = 0.1;
  controller = Make(config);
  out = Feed(*controller, 0.0, 2.0, 0.1, Target(0.6, 0.0));
  EXPECT_NEAR(out.command.linear_mps, -0.1, 1e-9);
}

TEST(FollowControllerTest, BadTimeRejectsTheFrameAndBrakes) {
  const FollowConfig config;
  auto controller = Make(config);
  FollowOutput out = Feed(*controller, 0.0, 3.0, 0.1, Target(4.0, 0.0));
  const double moving = out.command.linear_mps;
  ASSERT_GT(moving, 0.5);
  for (const double bad_time : {double{NAN}, double{INFINITY}, 1.0 /* before 2.9 */}) {
    out = controller->Update(bad_time, {}, Target(4.0, 0.0));
    EXPECT_EQ(out.input_status.code(), absl::StatusCode::kInvalidArgument) << bad_time;
    EXPECT_EQ(out.state, FollowState::kFollowing);  // untouched
    EXPECT_FALSE(out.target_seen);
  }
  // Three frames, each braking by one cycle_s of deceleration (0.25 m/s).
  EXPECT_NEAR(out.command.linear_mps,
              std::max(0.0, moving - 3 * config.max_linear_accel_mps2 * config.cycle_s), 1e-9);
  // Good time again: normal service, ramping from where it is.
  out = controller->Update(3.0, {}, Target(4.0, 0.0));
  EXPECT_TRUE(out.input_status.ok());
  EXPECT_EQ(out.state, FollowState::kFollowing);
}

TEST(FollowControllerTest, BadOdometryDropsTheObservationAndBrakes) {
  const FollowConfig config;
  auto controller = Make(config);
  FollowOutput out = Feed(*controller, 0.0, 3.0, 0.1, Target(4.0, 0.0));
  const double moving = out.command.linear_mps;
  out = controller->Update(3.0, Odometry{0.0, NAN, 0.0}, Target(4.0, 0.0));
  EXPECT_EQ(out.input_status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(out.target_seen);
  EXPECT_FALSE(out.target.has_value());
  EXPECT_EQ(out.state, FollowState::kPredicting);
  EXPECT_NEAR(out.command.linear_mps, moving - config.max_linear_accel_mps2 * 0.1, 1e-9);
}

TEST(FollowControllerTest, NonFiniteObservationIsDropped) {
  auto controller = Make();
  Feed(*controller, 0.0, 1.0, 0.1, Target(2.0, 0.0));
  FollowOutput out = controller->Update(1.0, {}, Target(NAN, 0.0));
  EXPECT_EQ(out.input_status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(out.state, FollowState::kPredicting);
  out = controller->Update(1.1, {}, Target(2.0, 0.0, /*score=*/NAN));
  EXPECT_FALSE(out.input_status.ok());
  EXPECT_FALSE(out.target_seen);
  ASSERT_TRUE(out.target.has_value());
  EXPECT_TRUE(std::isfinite(out.target->x_m));
}

}  // namespace
}  // namespace pmf::follow
