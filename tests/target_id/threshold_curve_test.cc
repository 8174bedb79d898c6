// The distance-dependent threshold (paper 000 section 3.3): 30 % of the
// predicted matches, linear between sampled distances, clamped outside, and
// never below the floor.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/target_id/threshold_curve.h"

namespace pmf::target_id {
namespace {

ThresholdCurve Curve(double floor = 0.0) {
  auto curve = ThresholdCurve::Create(/*distances_m=*/{1.0, 2.0, 4.0},
                                      /*predicted=*/{100.0, 50.0, 10.0}, /*fraction=*/0.3, floor);
  EXPECT_TRUE(curve.ok()) << curve.status();
  return curve.ok() ? *curve : ThresholdCurve{};
}

TEST(ThresholdCurveTest, ThirtyPercentAtSampledDistances) {
  const ThresholdCurve curve = Curve();
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/1.0), 30.0, 1e-9);
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/2.0), 15.0, 1e-9);
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/4.0), 3.0, 1e-9);
}

TEST(ThresholdCurveTest, LinearBetweenSamples) {
  const ThresholdCurve curve = Curve();
  EXPECT_NEAR(curve.Predicted(/*distance_m=*/1.5), 75.0, 1e-9);
  EXPECT_NEAR(curve.Predicted(/*distance_m=*/3.0), 30.0, 1e-9);
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/3.0), 9.0, 1e-9);
}

TEST(ThresholdCurveTest, ClampedOutsideSamples) {
  const ThresholdCurve curve = Curve();
  EXPECT_NEAR(curve.Predicted(/*distance_m=*/0.5), 100.0, 1e-9);
  EXPECT_NEAR(curve.Predicted(/*distance_m=*/9.0), 10.0, 1e-9);
  EXPECT_NEAR(curve.Predicted(std::nan("")), 100.0, 1e-9);
}

TEST(ThresholdCurveTest, NeverBelowTheFloor) {
  const ThresholdCurve curve = Curve(/*floor=*/8.0);
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/1.0), 30.0, 1e-9);
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/4.0), 8.0, 1e-9);  // 0.3 x 10 = 3 < 8
  EXPECT_NEAR(curve.Threshold(/*distance_m=*/9.0), 8.0, 1e-9);
}

TEST(ThresholdCurveTest, RejectsBadSamples) {
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 2.0}, {10.0}, 0.3, 0.0).ok());  // sizes differ
  EXPECT_FALSE(ThresholdCurve::Create({}, {}, 0.3, 0.0).ok());
  EXPECT_FALSE(ThresholdCurve::Create({2.0, 1.0}, {10.0, 5.0}, 0.3, 0.0).ok());  // not increasing
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 1.0}, {10.0, 5.0}, 0.3, 0.0).ok());
  EXPECT_FALSE(ThresholdCurve::Create({0.0, 1.0}, {10.0, 5.0}, 0.3, 0.0).ok());
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 2.0}, {10.0, -1.0}, 0.3, 0.0).ok());
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 2.0}, {10.0, 5.0}, 0.0, 0.0).ok());  // fraction
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 2.0}, {10.0, 5.0}, 1.5, 0.0).ok());
  EXPECT_FALSE(ThresholdCurve::Create({1.0, 2.0}, {10.0, 5.0}, 0.3, -1.0).ok());  // floor
  EXPECT_EQ(ThresholdCurve::Create({1.0}, {std::nan("")}, 0.3, 0.0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ThresholdCurveTest, SingleSampleIsConstant) {
  auto curve = ThresholdCurve::Create({1.0}, {40.0}, 0.3, 0.0);
  ASSERT_TRUE(curve.ok()) << curve.status();
  EXPECT_NEAR(curve->Threshold(0.5), 12.0, 1e-9);
  EXPECT_NEAR(curve->Threshold(3.0), 12.0, 1e-9);
}

}  // namespace
}  // namespace pmf::target_id
