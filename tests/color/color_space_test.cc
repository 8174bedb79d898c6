#include "pmf/color/color_space.h"

#include <gtest/gtest.h>

namespace pmf::color {
namespace {

TEST(RgbToHsvTest, PrimariesAndGrays) {
  const Hsv red = RgbToHsv({255, 0, 0});
  EXPECT_NEAR(red.hue_deg, 0.0f, 1e-4);
  EXPECT_NEAR(red.saturation, 1.0f, 1e-6);
  EXPECT_NEAR(red.value, 1.0f, 1e-6);
  EXPECT_NEAR(RgbToHsv({0, 255, 0}).hue_deg, 120.0f, 1e-4);
  EXPECT_NEAR(RgbToHsv({0, 0, 255}).hue_deg, 240.0f, 1e-4);
  EXPECT_NEAR(RgbToHsv({255, 0, 128}).hue_deg, 329.88f, 0.01);  // just below the wrap
  const Hsv gray = RgbToHsv({128, 128, 128});
  EXPECT_EQ(gray.hue_deg, 0.0f);
  EXPECT_EQ(gray.saturation, 0.0f);
  EXPECT_NEAR(gray.value, 128.0f / 255.0f, 1e-6);
  EXPECT_EQ(RgbToHsv({0, 0, 0}).saturation, 0.0f);
}

TEST(HsvToRgbTest, InvertsRgbToHsv) {
  for (const cv::Vec3b& rgb :
       {cv::Vec3b(255, 0, 0), cv::Vec3b(0, 0, 128), cv::Vec3b(210, 105, 30), cv::Vec3b(47, 79, 79),
        cv::Vec3b(255, 20, 147), cv::Vec3b(128, 128, 128), cv::Vec3b(0, 0, 0)}) {
    EXPECT_EQ(HsvToRgb(RgbToHsv(rgb)), rgb);
  }
  EXPECT_EQ(HsvToRgb({/*hue_deg=*/-120.0f, 1.0f, 1.0f}), cv::Vec3b(0, 0, 255));  // wraps to 240
}

// Reference values: CIE 15 with the sRGB white point, as in Bruce Lindbloom's calculator.
TEST(RgbToLabTest, WhiteBlackAndPrimaries) {
  const Lab white = RgbToLab({255, 255, 255});
  EXPECT_NEAR(white.l, 100.0f, 0.01);
  EXPECT_NEAR(white.a, 0.0f, 0.01);
  EXPECT_NEAR(white.b, 0.0f, 0.01);
  EXPECT_NEAR(RgbToLab({0, 0, 0}).l, 0.0f, 1e-4);
  const Lab red = RgbToLab({255, 0, 0});
  EXPECT_NEAR(red.l, 53.24f, 0.01);
  EXPECT_NEAR(red.a, 80.09f, 0.01);
  EXPECT_NEAR(red.b, 67.20f, 0.01);
  const Lab blue = RgbToLab({0, 0, 255});
  EXPECT_NEAR(blue.l, 32.30f, 0.01);
  EXPECT_NEAR(blue.a, 79.19f, 0.01);
  EXPECT_NEAR(blue.b, -107.86f, 0.01);
  EXPECT_NEAR(Chroma(RgbToLab({128, 128, 128})), 0.0f, 0.01);
}

struct De2000Pair {
  Lab x, y;
  float expected;
};

// Six of the 34 pairs of Sharma, Wu and Dalal (2005), table 1 (blue hue
// rotation, a neutral, the a* sign flip at the hue wrap, a large difference),
// expected values to the table's 4 decimals. The pairs that sit exactly on
// the 180 deg mean-hue boundary need double inputs; Lab here is float.
TEST(DeltaE2000Test, MatchesSharmasTestData) {
  const De2000Pair pairs[] = {
      {{50.0f, 2.6772f, -79.7751f}, {50.0f, 0.0f, -82.7485f}, 2.0425f},
      {{50.0f, 3.1571f, -77.2803f}, {50.0f, 0.0f, -82.7485f}, 2.8615f},
      {{50.0f, 0.0f, 0.0f}, {50.0f, -1.0f, 2.0f}, 2.3669f},
      {{50.0f, 2.49f, -0.001f}, {50.0f, -2.49f, 0.0009f}, 7.1792f},
      {{50.0f, 2.5f, 0.0f}, {73.0f, 25.0f, -18.0f}, 27.1492f},
      {{60.2574f, -34.0099f, 36.2677f}, {60.4626f, -34.1751f, 39.4387f}, 1.2644f},
  };
  for (const De2000Pair& pair : pairs) {
    EXPECT_NEAR(DeltaE2000(pair.x, pair.y), pair.expected, 2e-4);
    EXPECT_NEAR(DeltaE2000(pair.y, pair.x), pair.expected, 2e-4);  // symmetric
  }
  EXPECT_EQ(DeltaE2000({40.0f, 10.0f, -5.0f}, {40.0f, 10.0f, -5.0f}), 0.0f);
}

}  // namespace
}  // namespace pmf::color
