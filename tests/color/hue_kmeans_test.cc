#include "pmf/color/hue_kmeans.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace pmf::color {
namespace {

std::vector<ConePoint> Points(const std::vector<Hsv>& colors, int copies) {
  std::vector<ConePoint> points;
  for (int i = 0; i < copies; ++i) {
    for (const Hsv& hsv : colors) points.push_back(ToCone(hsv));
  }
  return points;
}

float HueGap(float a_deg, float b_deg) {
  const float d = std::fabs(a_deg - b_deg);
  return std::min(d, 360.0f - d);
}

TEST(ToConeTest, AchromaticPixelsSitOnTheAxis) {
  const ConePoint gray = ToCone({/*hue_deg=*/123.0f, /*saturation=*/0.0f, /*value=*/0.5f});
  EXPECT_EQ(gray.x, 0.0f);
  EXPECT_EQ(gray.y, 0.0f);
  EXPECT_EQ(gray.z, 0.5f);
  // A dark pixel's hue barely matters: chroma S * V is small.
  const ConePoint dark = ToCone({/*hue_deg=*/90.0f, /*saturation=*/1.0f, /*value=*/0.05f});
  EXPECT_NEAR(std::hypot(dark.x, dark.y), 0.05f, 1e-6);
}

TEST(ToConeTest, HueWrapsAroundExactly) {
  const ConePoint a = ToCone({359.0f, 1.0f, 1.0f});
  const ConePoint b = ToCone({1.0f, 1.0f, 1.0f});
  EXPECT_NEAR(std::hypot(a.x - b.x, a.y - b.y), 2.0 * std::sin(std::numbers::pi / 180.0),
              1e-5);  // 2 deg apart
  EXPECT_NEAR(ConeHueDeg({(a.x + b.x) / 2, (a.y + b.y) / 2, 1.0f}), 0.0f, 1e-3);
  EXPECT_NEAR(ConeHueDeg(ToCone({270.0f, 1.0f, 1.0f})), 270.0f, 1e-3);
  EXPECT_EQ(ConeHueDeg({0.0f, 0.0f, 0.3f}), 0.0f);
}

TEST(ConeKMeansTest, RedsEitherSideOfZeroAreOneCluster) {
  // Hues 355, 358, 2, 5 (red) and 235..245 (blue), k = 2.
  const std::vector<ConePoint> points = Points({{355.0f, 0.9f, 0.9f},
                                                {358.0f, 0.9f, 0.9f},
                                                {2.0f, 0.9f, 0.9f},
                                                {5.0f, 0.9f, 0.9f},
                                                {235.0f, 0.9f, 0.9f},
                                                {245.0f, 0.9f, 0.9f}},
                                               /*copies=*/10);
  const KMeansResult result = ConeKMeans(points, {.clusters = 2});
  ASSERT_EQ(result.centres.size(), 2u);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(result.labels[i], result.labels[0]);
  EXPECT_NE(result.labels[4], result.labels[0]);
  const int red = result.labels[0];
  EXPECT_LT(HueGap(ConeHueDeg(result.centres[red]), 0.0f), 0.5f);
  EXPECT_LT(HueGap(ConeHueDeg(result.centres[1 - red]), 240.0f), 0.5f);
}

TEST(ConeKMeansTest, FewerDistinctPointsThanClustersGiveFewerCentres) {
  const std::vector<ConePoint> points = Points({{0.0f, 1.0f, 1.0f}, {120.0f, 1.0f, 1.0f}}, 5);
  const KMeansResult result = ConeKMeans(points, {.clusters = 3});
  EXPECT_EQ(result.centres.size(), 2u);
  EXPECT_NEAR(result.sum_of_squares, 0.0, 1e-9);
  EXPECT_TRUE(ConeKMeans({}, {.clusters = 3}).centres.empty());
}

TEST(ConeKMeansTest, SameInputSameClusters) {
  std::vector<Hsv> colors;
  for (int i = 0; i < 200; ++i) {
    colors.push_back(
        {static_cast<float>((i * 37) % 360), 0.2f + 0.004f * (i % 200), 0.3f + 0.003f * (i % 100)});
  }
  const std::vector<ConePoint> points = Points(colors, 1);
  const KMeansResult first = ConeKMeans(points, {.clusters = 4});
  const KMeansResult second = ConeKMeans(points, {.clusters = 4});
  EXPECT_EQ(first.labels, second.labels);
  EXPECT_EQ(first.sum_of_squares, second.sum_of_squares);
}

}  // namespace
}  // namespace pmf::color
