// The scene-light estimate and correction, and the naming rules of issue 21
// it works with: dark chromatic colours by hue, the fabric before a print, a
// shadowed hue before black.
#include "pmf/color/scene_light.h"

#include <optional>

#include <gtest/gtest.h>

#include "pmf/color/clothing_region.h"
#include "pmf/color/color_names.h"
#include "pmf/color/color_space.h"
#include "pmf/color/dominant_colors.h"

namespace pmf::color {
namespace {

using FamilyOrError = std::optional<ColorFamily>;

// A frame of one BGR colour.
cv::Mat Uniform(cv::Vec3b bgr) {
  return cv::Mat(120, 160, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
}

TEST(SceneLightTest, ANormallyExposedNeutralFrameIsLeftAlone) {
  // sRGB 118 is linear 0.18: the target key itself.
  const SceneLight light = EstimateSceneLight(Uniform({118, 118, 118}), SceneLightConfig{});
  EXPECT_NEAR(light.exposure_gain, 1.0f, 0.02f);
  for (float g : light.gain) EXPECT_NEAR(g, 1.0f, 0.02f);
  EXPECT_EQ(light.Correct({200, 30, 30}), cv::Vec3b(200, 30, 30));
}

TEST(SceneLightTest, ADimFrameWithALampIsBrightenedUpToTheExposureLimit) {
  const SceneLightConfig config;
  // sRGB 40 is linear 0.021: 8.5x below the key; a clipped lamp on 2 % of the
  // frame is its white point, so the gain stops at max_exposure_gain.
  cv::Mat frame = Uniform({40, 40, 40});
  frame(cv::Rect(0, 0, 16, 24)).setTo(cv::Scalar(255, 255, 255));
  const SceneLight light = EstimateSceneLight(frame, config);
  EXPECT_FLOAT_EQ(light.exposure_gain, config.max_exposure_gain);
  const cv::Vec3b corrected = light.Correct({40, 40, 40});
  EXPECT_NEAR(LinearFromSrgb(corrected[0]), config.max_exposure_gain * LinearFromSrgb(40), 0.003);
}

TEST(SceneLightTest, ADimFrameWithoutBrightPartsIsBrightenedUntilItsWhitePointNearsClipping) {
  const SceneLightConfig config;
  // A dim room whose brightest thing, a white shirt in shade on 4 % of the
  // frame, reaches sRGB 170 (linear 0.40): the frame may be brightened past
  // max_exposure_gain until that shirt is at white_point_target.
  cv::Mat frame = Uniform({40, 40, 40});
  frame(cv::Rect(0, 0, 24, 32)).setTo(cv::Scalar(170, 170, 170));
  const SceneLight light = EstimateSceneLight(frame, config);
  EXPECT_NEAR(light.exposure_gain, config.white_point_target / LinearFromSrgb(170), 0.01);
  EXPECT_GT(light.exposure_gain, config.max_exposure_gain);
  EXPECT_EQ(NameColor(light.Correct({170, 170, 170})).family, ColorFamily::kWhite);
  // A frame dark throughout stops at max_white_point_gain.
  EXPECT_FLOAT_EQ(EstimateSceneLight(Uniform({40, 40, 40}), config).exposure_gain,
                  config.max_white_point_gain);
  // Without the extension it stops at max_exposure_gain.
  SceneLightConfig capped;
  capped.max_white_point_gain = 1.0f;
  EXPECT_FLOAT_EQ(EstimateSceneLight(frame, capped).exposure_gain, capped.max_exposure_gain);
}

TEST(SceneLightTest, ABrightFrameIsNeverDarkened) {
  const SceneLight light = EstimateSceneLight(Uniform({230, 230, 230}), SceneLightConfig{});
  EXPECT_FLOAT_EQ(light.exposure_gain, 1.0f);
}

TEST(SceneLightTest, AColourCastIsCorrectedWithinItsBand) {
  SceneLightConfig config;
  config.max_white_balance_gain = 4.0f;  // wide enough to cancel this cast
  // Warm light on gray: BGR (90, 118, 140).
  const SceneLight light = EstimateSceneLight(Uniform({90, 118, 140}), config);
  const cv::Vec3b corrected = light.Correct({140, 118, 90});  // (R, G, B)
  EXPECT_NEAR(corrected[0], corrected[2], 2);
  EXPECT_NEAR(corrected[0], corrected[1], 2);
  // The default band corrects part of it, in the right direction.
  const SceneLight banded = EstimateSceneLight(Uniform({90, 118, 140}), SceneLightConfig{});
  EXPECT_LT(banded.gain[0], banded.gain[1]);
  EXPECT_GT(banded.gain[2], banded.gain[1]);
  EXPECT_NEAR(banded.gain[2] / banded.gain[1], 1.25f, 0.01f);
}

TEST(SceneLightTest, OffOrEmptyMeansNoCorrection) {
  SceneLightConfig off;
  off.correct = false;
  EXPECT_FLOAT_EQ(EstimateSceneLight(Uniform({20, 20, 20}), off).gain[0], 1.0f);
  EXPECT_FLOAT_EQ(EstimateSceneLight(cv::Mat(), SceneLightConfig{}).gain[0], 1.0f);
}

TEST(SceneLightTest, ConfigBoundsAreChecked) {
  SceneLightConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.max_exposure_gain = 0.5f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.target_key = 0.0f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.max_white_balance_gain = 0.9f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.max_white_point_gain = 0.9f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.white_point_share = 0.0f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.white_point_target = 1.5f;
  EXPECT_FALSE(config.Validate().ok());
}

// Colours from the unseen colour set's clusters (docs/clothing.md).
TEST(HueRuleTest, DarkButChromaticColoursAreNamedByTheirHue) {
  EXPECT_EQ(NameColor({7, 6, 31}).family, ColorFamily::kBlue);       // navy jacket in shade
  EXPECT_EQ(NameColor({81, 112, 138}).family, ColorFamily::kBlue);   // faded denim
  EXPECT_EQ(NameColor({20, 45, 25}).family, ColorFamily::kGreen);    // dark green T-shirt, dim
  EXPECT_EQ(NameColor({60, 15, 25}).family, ColorFamily::kRed);      // burgundy, dim
  EXPECT_EQ(NameColor({4, 4, 9}).family, ColorFamily::kBlack);       // black: no hue to speak of
  EXPECT_EQ(NameColor({47, 79, 79}).family, ColorFamily::kGray);     // dark slate gray names itself
  EXPECT_EQ(NameColor({112, 128, 144}).family, ColorFamily::kGray);  // slate gray names itself
}

TEST(FabricFirstTest, AWhiteShirtWithALargeBlackPrintIsWhite) {
  // A 60 x 60 white region with a 44 x 44 black print in its middle: the
  // print covers 54 %, the white fabric around it 46 %.
  cv::Mat region(60, 60, CV_8UC3, cv::Scalar(250, 250, 250));
  region(cv::Rect(8, 8, 44, 44)).setTo(cv::Scalar(10, 10, 10));
  const auto colors = DominantColors(region, {0, 0, 60, 60}, ColorConfig{});
  ASSERT_TRUE(colors.ok());
  ASSERT_GE(colors->size(), 2u);
  EXPECT_EQ(colors->front().family, ColorFamily::kWhite);
  EXPECT_GT((*colors)[1].fraction, colors->front().fraction);  // the print is larger, still second
  ColorConfig largest_first;
  largest_first.min_fabric_share = 1.0f;
  const auto by_size = DominantColors(region, {0, 0, 60, 60}, largest_first);
  ASSERT_TRUE(by_size.ok());
  EXPECT_EQ(by_size->front().family, ColorFamily::kBlack);
}

// A 60 x 60 region, `top` on its upper `top_rows` rows and `bottom` below (BGR).
cv::Mat TwoTone(cv::Vec3b top, int top_rows, cv::Vec3b bottom) {
  cv::Mat region(60, 60, CV_8UC3, cv::Scalar(bottom[0], bottom[1], bottom[2]));
  region(cv::Rect(0, 0, 60, top_rows)).setTo(cv::Scalar(top[0], top[1], top[2]));
  return region;
}

FamilyOrError FirstFamily(const cv::Mat& region) {
  const auto colors = DominantColors(region, {0, 0, 60, 60}, ColorConfig{});
  if (!colors.ok() || colors->empty()) return std::nullopt;
  return colors->front().family;
}

TEST(ShadowedHueTest, NavyClothMostlyInShadowIsBlue) {
  // 70 % folds at BGR (8, 4, 4), near black, 30 % lit navy (70, 30, 20): L* 13.
  EXPECT_EQ(FirstFamily(TwoTone({70, 30, 20}, 18, {8, 4, 4})), ColorFamily::kBlue);
  // Burgundy the same way.
  EXPECT_EQ(FirstFamily(TwoTone({35, 20, 120}, 18, {6, 4, 8})), ColorFamily::kRed);
}

TEST(ShadowedHueTest, BlackClothStaysBlack) {
  // Black cloth's lit parts are gray, not coloured.
  EXPECT_EQ(FirstFamily(TwoTone({90, 90, 90}, 18, {8, 8, 8})), ColorFamily::kBlack);
  // A light hue beside black is another garment or the background (L* > 30).
  EXPECT_EQ(FirstFamily(TwoTone({230, 190, 120}, 18, {8, 8, 8})), ColorFamily::kBlack);
  // A dark hue on 15 % (9 of 60 rows), under min_shadowed_hue_share, is a
  // strap or a shadowed arm.
  EXPECT_EQ(FirstFamily(TwoTone({70, 30, 20}, 9, {8, 4, 4})), ColorFamily::kBlack);
}

TEST(TrouserFloorTest, ASmallWalkersThighPatchIsGrownNotDropped) {
  // A walker ~60 px tall: neck (100, 20), hips y 38, knees y 50: the thigh
  // patch would be 3 px.
  core::Person person;
  person.at(core::KeypointId::kNeck) = {100.0f, 20.0f, 0.9f};
  person.at(core::KeypointId::kLeftHip) = {103.0f, 38.0f, 0.9f};
  person.at(core::KeypointId::kRightHip) = {97.0f, 38.0f, 0.9f};
  person.at(core::KeypointId::kLeftKnee) = {103.0f, 50.0f, 0.9f};
  person.at(core::KeypointId::kRightKnee) = {97.0f, 50.0f, 0.9f};
  const auto region = TrouserRegion(person, {640, 480}, 0.1f);
  ASSERT_TRUE(region.has_value());
  EXPECT_GE(region->width, kMinRegionSidePx);
  EXPECT_GE(region->height, kMinRegionSidePx);
}

}  // namespace
}  // namespace pmf::color
