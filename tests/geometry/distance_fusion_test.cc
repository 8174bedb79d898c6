#include "pmf/geometry/distance_fusion.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace pmf::geometry {
namespace {

TEST(FuseDistancesTest, WeightsByInverseVariance) {
  // sd 0.1 and 0.2 m: weights 100 and 25, so 4/5 and 1/5.
  const auto fused = FuseDistances({/*distance_m=*/5.0, /*sd_m=*/0.1}, {5.5, 0.2}, 3.0);
  ASSERT_TRUE(fused.has_value());
  EXPECT_NEAR(fused->distance_m, 5.1, 1e-12);
  EXPECT_NEAR(fused->sd_m, 1.0 / std::sqrt(125.0), 1e-12);
}

TEST(FuseDistancesTest, EqualErrorsAverage) {
  const auto fused = FuseDistances({4.0, 0.3}, {4.4, 0.3}, 3.0);
  ASSERT_TRUE(fused.has_value());
  EXPECT_NEAR(fused->distance_m, 4.2, 1e-12);
  EXPECT_NEAR(fused->sd_m, 0.3 / std::sqrt(2.0), 1e-12);
}

TEST(FuseDistancesTest, DisagreementBeyondTheGateRefuses) {
  // Difference 1 m, its sd hypot(0.1, 0.2) = 0.224 m: 4.5 sd apart.
  EXPECT_FALSE(FuseDistances({5.0, 0.1}, {6.0, 0.2}, 3.0));
  EXPECT_TRUE(FuseDistances({5.0, 0.1}, {6.0, 0.2}, 5.0));
}

TEST(FuseDistancesTest, BadInputRefuses) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FuseDistances({nan, 0.1}, {5.0, 0.1}, 3.0));
  EXPECT_FALSE(FuseDistances({5.0, 0.0}, {5.0, 0.1}, 3.0));
  EXPECT_FALSE(FuseDistances({-1.0, 0.1}, {5.0, 0.1}, 3.0));
  EXPECT_FALSE(FuseDistances({5.0, 0.1}, {5.0, 0.1}, 0.0));
}

}  // namespace
}  // namespace pmf::geometry
