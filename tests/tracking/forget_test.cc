// Eq. 4 at the corners of its curve: forget = 1 + ln(Th_t - Th_w / min(Th_w,
// w) * elapsed); a track goes when forget < 0, i.e. when the argument < 1/e.
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace {

constexpr double kInvE = 1.0 / std::numbers::e;  // 0.367879...
// Around a boundary: far above the rounding of ln and of the products.
constexpr double kStepS = 1e-6;

const ForgetConfig kOriginal{/*th_t_s=*/30.0, /*th_w=*/10.0};

TEST(ForgetScoreTest, FreshTrackScoresOnePlusLnThT) {
  // 1 + ln(30) = 4.401197...
  EXPECT_NEAR(ForgetScore(kOriginal, /*weight=*/10.0, /*elapsed_s=*/0.0), 1.0 + std::log(30.0),
              1e-12);
  EXPECT_NEAR(ForgetScore(kOriginal, /*weight=*/1.0, /*elapsed_s=*/0.0), 1.0 + std::log(30.0),
              1e-12);
}

TEST(ForgetScoreTest, HeavyTrackKeptUntilThTMinusInvE) {
  // weight >= Th_w: argument = 30 - elapsed, < 1/e after 30 - 0.367879 =
  // 29.632121 s.
  const double boundary_s = 30.0 - kInvE;
  for (double weight : {10.0, 11.0, 1000.0}) {
    EXPECT_GE(ForgetScore(kOriginal, weight, boundary_s - kStepS), 0.0) << weight;
    EXPECT_LT(ForgetScore(kOriginal, weight, boundary_s + kStepS), 0.0) << weight;
  }
  // Halfway the argument is 15: 1 + ln 15 = 3.708050.
  EXPECT_NEAR(ForgetScore(kOriginal, /*weight=*/10.0, /*elapsed_s=*/15.0), 1.0 + std::log(15.0),
              1e-12);
}

TEST(ForgetScoreTest, OneOffSightingForgottenTenTimesSooner) {
  // weight 1: argument = 30 - 10 elapsed, < 1/e after (30 - 1/e) / 10 =
  // 2.9632121 s.
  const double boundary_s = (30.0 - kInvE) / 10.0;
  EXPECT_GE(ForgetScore(kOriginal, /*weight=*/1.0, boundary_s - kStepS), 0.0);
  EXPECT_LT(ForgetScore(kOriginal, /*weight=*/1.0, boundary_s + kStepS), 0.0);
  // weight 5: twice as fast as weight >= 10, boundary (30 - 1/e) / 2 = 14.816 s.
  EXPECT_GE(ForgetScore(kOriginal, /*weight=*/5.0, (30.0 - kInvE) / 2.0 - kStepS), 0.0);
  EXPECT_LT(ForgetScore(kOriginal, /*weight=*/5.0, (30.0 - kInvE) / 2.0 + kStepS), 0.0);
}

TEST(ForgetScoreTest, NonPositiveArgumentIsMinusInfinity) {
  constexpr double kMinusInf = -std::numeric_limits<double>::infinity();
  // weight 10, elapsed 30 s: argument exactly 0.
  EXPECT_EQ(ForgetScore(kOriginal, /*weight=*/10.0, /*elapsed_s=*/30.0), kMinusInf);
  EXPECT_EQ(ForgetScore(kOriginal, /*weight=*/1.0, /*elapsed_s=*/4.0), kMinusInf);
  // A weight of 0 would divide by zero: never kept.
  EXPECT_EQ(ForgetScore(kOriginal, /*weight=*/0.0, /*elapsed_s=*/0.0), kMinusInf);
}

TEST(ForgetScoreTest, VipKeptLongerThanNone) {
  const TrackerConfig config;
  // 100 s without an update at weight 10: 30 - 100 < 0 for none;
  // 1 + ln(600 - 100) = 7.214608 for a VIP; 1 + ln(200) for an operator.
  EXPECT_LT(ForgetScore(config.forget(Role::kNone), 10.0, 100.0), 0.0);
  EXPECT_NEAR(ForgetScore(config.forget(Role::kVip), 10.0, 100.0), 1.0 + std::log(500.0), 1e-12);
  EXPECT_NEAR(ForgetScore(config.forget(Role::kOperator), 10.0, 100.0), 1.0 + std::log(200.0),
              1e-12);
}

TEST(TrackerConfigTest, RolesPickTheirForgetConfig) {
  TrackerConfig config;
  config.forget_none = {1.0, 2.0};
  config.forget_operator = {3.0, 4.0};
  config.forget_vip = {5.0, 6.0};
  EXPECT_EQ(config.forget(Role::kNone).th_t_s, 1.0);
  EXPECT_EQ(config.forget(Role::kOperator).th_t_s, 3.0);
  EXPECT_EQ(config.forget(Role::kVip).th_w, 6.0);
}

TEST(TrackerConfigTest, DefaultsValidateAndBadValuesDoNot) {
  EXPECT_TRUE(TrackerConfig().Validate().ok());
  TrackerConfig config;
  config.color_fifo_size = 0;
  EXPECT_FALSE(config.Validate().ok());
  config = TrackerConfig();
  config.forget_vip.th_w = 0.0;
  EXPECT_FALSE(config.Validate().ok());
  config = TrackerConfig();
  config.match_threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::tracking
