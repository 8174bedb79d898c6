#include "pmf/color/color_names.h"

#include <cctype>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "pmf/color/color_space.h"
#include "pmf/color/css_colors.h"

namespace pmf::color {
namespace {

TEST(CssColorsTest, TableHasDistinctReadableNamesAndValues) {
  std::set<std::string> names;
  std::set<int> values;
  std::set<ColorFamily> families;
  for (const CssColor& color : CssColors()) {
    names.insert(std::string(color.name));
    values.insert(color.rgb[0] << 16 | color.rgb[1] << 8 | color.rgb[2]);
    families.insert(color.family);
    for (const char c : color.name) {
      EXPECT_TRUE(std::islower(static_cast<unsigned char>(c)) || c == ' ') << color.name;
    }
  }
  EXPECT_EQ(CssColors().size(), kNumCssColors);
  EXPECT_EQ(names.size(), kNumCssColors);
  EXPECT_EQ(values.size(), kNumCssColors);
  EXPECT_EQ(families.size(), kNumColorFamilies);  // every family has at least one name
}

TEST(NameColorTest, EveryCssColorNamesItself) {
  for (const CssColor& color : CssColors()) {
    const NamedColor named = NameColor(color.rgb);
    EXPECT_EQ(named.name, color.name);
    EXPECT_EQ(named.family, color.family) << color.name;
  }
}

TEST(NameColorTest, CarriesTheColourItsHsvAndNoFraction) {
  const NamedColor named = NameColor({/*r=*/178, /*g=*/34, /*b=*/34});
  EXPECT_EQ(named.name, "firebrick");
  EXPECT_EQ(named.family, ColorFamily::kRed);
  EXPECT_EQ(named.rgb, cv::Vec3b(178, 34, 34));
  EXPECT_NEAR(named.hue_deg, 0.0f, 1e-4);
  EXPECT_NEAR(named.saturation, 144.0f / 178.0f, 1e-5);
  EXPECT_NEAR(named.value, 178.0f / 255.0f, 1e-5);
  EXPECT_EQ(named.fraction, 0.0f);
}

TEST(NameColorTest, DarkSaturatedColoursAreNotBlack) {
  EXPECT_EQ(NameColor({0, 0, 128}).family, ColorFamily::kBlue);     // navy: L* 13, C* 80
  EXPECT_EQ(NameColor({20, 30, 70}).family, ColorFamily::kBlue);    // navy uniform
  EXPECT_EQ(NameColor({100, 0, 0}).family, ColorFamily::kRed);      // oxblood
  EXPECT_EQ(NameColor({0, 80, 40}).family, ColorFamily::kGreen);    // bottle green
  EXPECT_EQ(NameColor({75, 0, 130}).family, ColorFamily::kPurple);  // indigo
}

TEST(NameColorTest, NeutralsByLightness) {
  // Black below L* ~ 25 (sRGB 59), white above L* ~ 92 (sRGB 232); see NameColor.
  EXPECT_EQ(NameColor({40, 40, 40}).family, ColorFamily::kBlack);
  EXPECT_EQ(NameColor({56, 56, 56}).family, ColorFamily::kBlack);
  EXPECT_EQ(NameColor({62, 62, 62}).family, ColorFamily::kGray);
  EXPECT_EQ(NameColor({128, 128, 128}).name, "gray");
  EXPECT_EQ(NameColor({228, 228, 228}).family, ColorFamily::kGray);
  EXPECT_EQ(NameColor({236, 236, 236}).family, ColorFamily::kWhite);
  EXPECT_EQ(NameColor({245, 245, 245}).name, "white smoke");
}

TEST(NameColorTest, ChromaGateIgnoresTheHueOfNearNeutrals) {
  // A gray under warm light (C* ~ 4.7) is gray, not "dark khaki" or a brown.
  const cv::Vec3b warm_gray(130, 128, 120);
  ASSERT_LT(Chroma(RgbToLab(warm_gray)), kAchromaticChroma);
  EXPECT_EQ(NameColor(warm_gray).family, ColorFamily::kGray);
  // Inside the gate only gate-inside names: a neutral (55, 55, 55) is not "dark slate gray".
  EXPECT_EQ(NameColor({55, 55, 55}).name, "black");
}

TEST(NameColorTest, PalePastelsKeepTheirHue) {
  EXPECT_EQ(NameColor({230, 220, 250}).family, ColorFamily::kPurple);  // lavender shirt
  EXPECT_EQ(NameColor({170, 200, 235}).family, ColorFamily::kBlue);    // light blue shirt
  EXPECT_EQ(NameColor({250, 200, 210}).family, ColorFamily::kPink);
  EXPECT_EQ(NameColor({250, 245, 170}).family, ColorFamily::kYellow);
}

TEST(OriginalFamilyTest, FollowsTheOriginalThresholds) {
  // In percent: V <= 18 black; S <= 20 and 26 < V <= 70 gray; S <= 20 and V >= 70 white.
  EXPECT_EQ(OriginalFamily(/*hue_deg=*/240.0f, /*saturation=*/1.0f, /*value=*/0.18f),
            ColorFamily::kBlack);
  EXPECT_EQ(OriginalFamily(0.0f, 0.1f, 0.5f), ColorFamily::kGray);
  EXPECT_EQ(OriginalFamily(0.0f, 0.2f, 0.7f), ColorFamily::kGray);  // 70 is gray first
  EXPECT_EQ(OriginalFamily(0.0f, 0.1f, 0.9f), ColorFamily::kWhite);
  // Otherwise the pure hue's name.
  EXPECT_EQ(OriginalFamily(0.0f, 0.5f, 0.5f), ColorFamily::kRed);
  EXPECT_EQ(OriginalFamily(120.0f, 0.5f, 0.5f), ColorFamily::kGreen);
  EXPECT_EQ(OriginalFamily(240.0f, 0.5f, 0.5f), ColorFamily::kBlue);
  EXPECT_EQ(OriginalFamily(358.0f, 0.9f, 0.9f), ColorFamily::kRed);
}

TEST(OriginalFamilyTest, HasTheGapThatMakesDarkGraysRed) {
  // S <= 20 with 18 < V <= 26 matches no achromatic rule: a charcoal (0.22 V)
  // falls through to its (meaningless) hue 0, red.
  EXPECT_EQ(OriginalFamily(/*hue_deg=*/0.0f, /*saturation=*/0.0f, /*value=*/0.22f),
            ColorFamily::kRed);
}

}  // namespace
}  // namespace pmf::color
