#include "pmf/color/dominant_colors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/color/color_space.h"
#include "synthetic_patch.h"

namespace pmf::color {
namespace {

using testing::FlatPatch;
using testing::kMildNoiseSigma;
using testing::StripedPatch;

const cv::Size kPatchSize(/*width=*/64, /*height=*/64);

cv::Rect Whole(const cv::Mat& image) { return {0, 0, image.cols, image.rows}; }

struct FamilyPatch {
  ColorFamily family;
  cv::Vec3b rgb;
  const char* what;
};

// Pure CSS colours of each family, then fabric shades a person would name
// that way (values picked by eye, not from the name table).
const std::vector<FamilyPatch>& FamilyPatches() {
  static const std::vector<FamilyPatch> kPatches = {
      {ColorFamily::kPink, {255, 192, 203}, "pink"},
      {ColorFamily::kPink, {255, 105, 180}, "hot pink"},
      {ColorFamily::kPink, {255, 20, 147}, "deep pink"},
      {ColorFamily::kPink, {220, 150, 170}, "dusty rose"},
      {ColorFamily::kPink, {230, 80, 150}, "fuchsia-pink jersey"},
      {ColorFamily::kPink, {250, 200, 210}, "pale pink shirt"},
      {ColorFamily::kRed, {255, 0, 0}, "red"},
      {ColorFamily::kRed, {220, 20, 60}, "crimson"},
      {ColorFamily::kRed, {178, 34, 34}, "firebrick"},
      {ColorFamily::kRed, {139, 0, 0}, "dark red"},
      {ColorFamily::kRed, {200, 30, 40}, "red football shirt"},
      {ColorFamily::kRed, {120, 20, 35}, "burgundy"},
      {ColorFamily::kOrange, {255, 165, 0}, "orange"},
      {ColorFamily::kOrange, {255, 140, 0}, "dark orange"},
      {ColorFamily::kOrange, {255, 127, 80}, "coral"},
      {ColorFamily::kOrange, {255, 100, 0}, "hi-vis orange"},
      {ColorFamily::kOrange, {255, 120, 0}, "safety orange"},
      {ColorFamily::kYellow, {255, 255, 0}, "yellow"},
      {ColorFamily::kYellow, {255, 215, 0}, "gold"},
      {ColorFamily::kYellow, {240, 230, 140}, "khaki"},
      {ColorFamily::kYellow, {250, 240, 80}, "lemon"},
      {ColorFamily::kYellow, {250, 245, 170}, "pale yellow"},
      {ColorFamily::kYellow, {240, 220, 60}, "sunflower"},
      {ColorFamily::kBrown, {139, 69, 19}, "saddle brown"},
      {ColorFamily::kBrown, {160, 82, 45}, "sienna"},
      {ColorFamily::kBrown, {210, 105, 30}, "chocolate"},
      {ColorFamily::kBrown, {210, 180, 140}, "tan"},
      {ColorFamily::kBrown, {90, 55, 35}, "dark brown leather"},
      {ColorFamily::kBrown, {195, 150, 100}, "camel"},
      {ColorFamily::kBrown, {100, 60, 40}, "chocolate-brown corduroy"},
      {ColorFamily::kGreen, {0, 128, 0}, "green"},
      {ColorFamily::kGreen, {34, 139, 34}, "forest green"},
      {ColorFamily::kGreen, {50, 205, 50}, "lime green"},
      {ColorFamily::kGreen, {128, 128, 0}, "olive"},
      {ColorFamily::kGreen, {0, 100, 0}, "dark green"},
      {ColorFamily::kGreen, {75, 83, 32}, "army green"},
      {ColorFamily::kGreen, {0, 80, 40}, "bottle green"},
      {ColorFamily::kCyan, {0, 255, 255}, "cyan"},
      {ColorFamily::kCyan, {64, 224, 208}, "turquoise"},
      {ColorFamily::kCyan, {0, 206, 209}, "dark turquoise"},
      {ColorFamily::kCyan, {127, 255, 212}, "aquamarine"},
      {ColorFamily::kCyan, {30, 200, 200}, "turquoise swimsuit"},
      {ColorFamily::kCyan, {100, 220, 230}, "aqua top"},
      {ColorFamily::kBlue, {0, 0, 255}, "blue"},
      {ColorFamily::kBlue, {0, 0, 128}, "navy"},
      {ColorFamily::kBlue, {65, 105, 225}, "royal blue"},
      {ColorFamily::kBlue, {30, 144, 255}, "dodger blue"},
      {ColorFamily::kBlue, {135, 206, 235}, "sky blue"},
      {ColorFamily::kBlue, {60, 90, 140}, "denim"},
      {ColorFamily::kBlue, {20, 60, 120}, "dark denim jeans"},
      {ColorFamily::kBlue, {40, 70, 140}, "mid-blue jeans"},
      {ColorFamily::kBlue, {30, 45, 80}, "dark denim"},
      {ColorFamily::kBlue, {20, 30, 70}, "navy uniform"},
      {ColorFamily::kBlue, {170, 200, 235}, "light blue shirt"},
      {ColorFamily::kPurple, {128, 0, 128}, "purple"},
      {ColorFamily::kPurple, {75, 0, 130}, "indigo"},
      {ColorFamily::kPurple, {148, 0, 211}, "dark violet"},
      {ColorFamily::kPurple, {147, 112, 219}, "medium purple"},
      {ColorFamily::kPurple, {221, 160, 221}, "plum"},
      {ColorFamily::kPurple, {140, 80, 180}, "violet hoodie"},
      {ColorFamily::kPurple, {190, 170, 220}, "lilac"},
      {ColorFamily::kWhite, {255, 255, 255}, "white"},
      {ColorFamily::kWhite, {255, 250, 250}, "snow"},
      {ColorFamily::kWhite, {255, 255, 240}, "ivory"},
      {ColorFamily::kWhite, {245, 243, 238}, "off-white"},
      {ColorFamily::kWhite, {238, 238, 242}, "white shirt, cool light"},
      {ColorFamily::kGray, {128, 128, 128}, "gray"},
      {ColorFamily::kGray, {169, 169, 169}, "dark gray"},
      {ColorFamily::kGray, {192, 192, 192}, "silver"},
      {ColorFamily::kGray, {105, 105, 105}, "dim gray"},
      {ColorFamily::kGray, {112, 128, 144}, "slate gray"},
      {ColorFamily::kGray, {150, 150, 150}, "heather gray"},
      {ColorFamily::kGray, {75, 75, 78}, "charcoal"},
      {ColorFamily::kBlack, {0, 0, 0}, "black"},
      {ColorFamily::kBlack, {20, 20, 20}, "black jeans"},
      {ColorFamily::kBlack, {30, 30, 35}, "black jacket"},
      {ColorFamily::kBlack, {45, 45, 48}, "faded black"},
      {ColorFamily::kBlack, {35, 30, 28}, "black wool"},
  };
  return kPatches;
}

TEST(DominantColorsTest, DominantFamilyOfEverySyntheticPatchIsRight) {
  const ColorConfig config;
  std::map<ColorFamily, std::pair<int, int>> right_of_total;
  for (const FamilyPatch& patch : FamilyPatches()) {
    const cv::Mat image = FlatPatch(patch.rgb, kPatchSize, kMildNoiseSigma);
    const auto colors = DominantColors(image, Whole(image), config);
    ASSERT_TRUE(colors.ok()) << colors.status();
    ASSERT_FALSE(colors->empty());
    const NamedColor& dominant = colors->front();
    EXPECT_EQ(dominant.family, patch.family)
        << patch.what << ": named " << dominant.name << " (" << FamilyName(dominant.family) << ")";
    auto& [right, total] = right_of_total[patch.family];
    right += dominant.family == patch.family ? 1 : 0;
    ++total;
  }
  std::printf("dominant family of noisy (sigma %.0f) %dx%d patches, per family:\n", kMildNoiseSigma,
              kPatchSize.width, kPatchSize.height);
  for (const auto& [family, counts] : right_of_total) {
    std::printf("  %-7s %d/%d\n", std::string(FamilyName(family)).c_str(), counts.first,
                counts.second);
  }
  EXPECT_EQ(right_of_total.size(), kNumColorFamilies);
}

TEST(DominantColorsTest, PlainPatchIsOneColourNotItsNoiseSplitThreeWays) {
  const cv::Mat image = FlatPatch({/*r=*/200, /*g=*/30, /*b=*/40}, kPatchSize, kMildNoiseSigma);
  const auto colors = DominantColors(image, Whole(image), ColorConfig{});
  ASSERT_TRUE(colors.ok()) << colors.status();
  ASSERT_EQ(colors->size(), 1u);
  EXPECT_EQ(colors->front().family, ColorFamily::kRed);
  EXPECT_NEAR(colors->front().fraction, 1.0f, 1e-6);
}

TEST(DominantColorsTest, SeventyThirtyRedBlue) {
  const cv::Mat image = StripedPatch({{{200, 20, 30}, 0.7f}, {{30, 50, 200}, 0.3f}},
                                     {/*width=*/80, /*height=*/100}, kMildNoiseSigma);
  const auto colors = DominantColors(image, Whole(image), ColorConfig{});
  ASSERT_TRUE(colors.ok()) << colors.status();
  ASSERT_EQ(colors->size(), 2u);
  EXPECT_EQ((*colors)[0].family, ColorFamily::kRed);
  EXPECT_NEAR((*colors)[0].fraction, 0.7f, 0.02);  // sampling grid rows, see max_samples
  EXPECT_EQ((*colors)[1].family, ColorFamily::kBlue);
  EXPECT_NEAR((*colors)[1].fraction, 0.3f, 0.02);
  EXPECT_NEAR((*colors)[0].hue_deg, 356.7f, 1.5);  // hue of (200, 20, 30)
  EXPECT_NEAR((*colors)[1].hue_deg, 232.9f, 1.5);  // hue of (30, 50, 200)
  // Mean colours of the clusters, within the noise.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR((*colors)[0].rgb[c], cv::Vec3b(200, 20, 30)[c], 2);
}

TEST(DominantColorsTest, HuesEitherSideOfZeroAreOneRed) {
  // 11 stripes of hue 355, 356, ..., 359, 0, 1, ..., 5 deg at S = 0.85, V = 0.8.
  std::vector<testing::Stripe> stripes;
  for (int hue = -5; hue <= 5; ++hue) {
    stripes.push_back({HsvToRgb({static_cast<float>((hue + 360) % 360), 0.85f, 0.8f}), 1.0f / 11});
  }
  const cv::Mat image = StripedPatch(stripes, {/*width=*/66, /*height=*/110}, kMildNoiseSigma);
  const auto colors = DominantColors(image, Whole(image), ColorConfig{});
  ASSERT_TRUE(colors.ok()) << colors.status();
  ASSERT_EQ(colors->size(), 1u) << (*colors)[1].name;
  EXPECT_EQ(colors->front().family, ColorFamily::kRed);
  const float hue = colors->front().hue_deg;
  EXPECT_LT(std::min(hue, 360.0f - hue), 1.5f) << hue;  // circular mean ~0, not ~180
  EXPECT_NEAR(colors->front().saturation, 0.85f, 0.05);
  EXPECT_NEAR(colors->front().value, 0.8f, 0.03);
}

TEST(DominantColorsTest, SameImageSameColours) {
  const cv::Mat image = StripedPatch(
      {{{200, 20, 30}, 0.5f}, {{30, 50, 200}, 0.3f}, {{240, 240, 240}, 0.2f}}, {150, 220}, 20.0);
  const auto first = DominantColors(image, Whole(image), ColorConfig{});
  const auto second = DominantColors(image, Whole(image), ColorConfig{});
  ASSERT_TRUE(first.ok() && second.ok());
  ASSERT_EQ(first->size(), second->size());
  float total = 0.0f;
  for (std::size_t i = 0; i < first->size(); ++i) {
    EXPECT_EQ((*first)[i].name, (*second)[i].name);
    EXPECT_EQ((*first)[i].fraction, (*second)[i].fraction);
    total += (*first)[i].fraction;
  }
  EXPECT_NEAR(total, 1.0f, 1e-5);
}

TEST(DominantColorsTest, OnlyTheRoiCounts) {
  cv::Mat image = FlatPatch({0, 0, 255}, {100, 100}, 0.0);
  image(cv::Rect(20, 30, 40, 20)).setTo(cv::Scalar(0, 200, 0));  // BGR green block
  const auto colors = DominantColors(image, cv::Rect(20, 30, 40, 20), ColorConfig{});
  ASSERT_TRUE(colors.ok()) << colors.status();
  ASSERT_EQ(colors->size(), 1u);
  EXPECT_EQ(colors->front().family, ColorFamily::kGreen);
}

TEST(DominantColorsTest, BadInputIsInvalidArgument) {
  const cv::Mat image = FlatPatch({128, 128, 128}, {40, 30}, 0.0);
  const ColorConfig config;
  auto code = [&](const cv::Mat& mat, const cv::Rect& roi, const ColorConfig& c = ColorConfig{}) {
    return DominantColors(mat, roi, c).status().code();
  };
  using absl::StatusCode;
  EXPECT_EQ(code(cv::Mat(), {0, 0, 1, 1}), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(image, {5, 5, 0, 10}), StatusCode::kInvalidArgument);     // empty roi
  EXPECT_EQ(code(image, {5, 5, -3, 10}), StatusCode::kInvalidArgument);    // negative
  EXPECT_EQ(code(image, {100, 100, 5, 5}), StatusCode::kInvalidArgument);  // outside
  EXPECT_EQ(code(image, {30, 20, 20, 20}), StatusCode::kInvalidArgument);  // partly outside
  EXPECT_EQ(code(image, {-1, 0, 5, 5}), StatusCode::kInvalidArgument);
  cv::Mat gray(30, 40, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(code(gray, {0, 0, 10, 10}), StatusCode::kInvalidArgument);
  cv::Mat bgra(30, 40, CV_8UC4, cv::Scalar::all(128));
  EXPECT_EQ(code(bgra, {0, 0, 10, 10}), StatusCode::kInvalidArgument);
  cv::Mat float_bgr(30, 40, CV_32FC3, cv::Scalar::all(0.5));
  EXPECT_EQ(code(float_bgr, {0, 0, 10, 10}), StatusCode::kInvalidArgument);
  ColorConfig no_clusters;
  no_clusters.clusters = 0;
  EXPECT_EQ(code(image, {0, 0, 10, 10}, no_clusters), StatusCode::kInvalidArgument);
  EXPECT_TRUE(DominantColors(image, {39, 29, 1, 1}, config).ok());  // one pixel is fine
}

TEST(ColorConfigTest, DefaultsAreValidAndBoundsAreChecked) {
  EXPECT_TRUE(ColorConfig{}.Validate().ok());
  EXPECT_EQ(ColorConfig{}.clusters, 3);  // original k = 3
  auto invalid = [](auto mutate) {
    ColorConfig config;
    mutate(config);
    return config.Validate().code() == absl::StatusCode::kInvalidArgument;
  };
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.clusters = 17; }));
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.max_samples = 2; }));  // < clusters
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.max_iterations = 0; }));
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.attempts = 0; }));
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.merge_delta_e = -1.0f; }));
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.merge_delta_e = std::nanf(""); }));
  EXPECT_TRUE(invalid([](ColorConfig& c) { c.min_keypoint_score = 1.0f; }));
}

// Not an assertion: prints the cost of one shirt and one trouser region of a
// 200 x 300 px ROI each (a person ~2 m away in a 1280 px image). Median and
// minimum of many runs, since the machine is shared.
TEST(DominantColorsTest, TimingOfShirtPlusTrousers) {
  const cv::Mat shirt = StripedPatch(
      {{{200, 20, 30}, 0.6f}, {{240, 240, 240}, 0.25f}, {{30, 30, 30}, 0.15f}}, {200, 300}, 12.0);
  const cv::Mat trousers =
      StripedPatch({{{30, 45, 80}, 0.8f}, {{90, 90, 90}, 0.2f}}, {200, 300}, 12.0, /*seed=*/11);
  const ColorConfig config;
  std::vector<double> ms;
  for (int i = 0; i < 300; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const bool ok = DominantColors(shirt, Whole(shirt), config).ok() &&
                    DominantColors(trousers, Whole(trousers), config).ok();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
    ASSERT_TRUE(ok);
  }
  std::sort(ms.begin(), ms.end());
  std::printf("shirt + trousers (200x300 px each, max_samples %d): median %.3f ms, min %.3f ms\n",
              config.max_samples, ms[ms.size() / 2], ms.front());
}

}  // namespace
}  // namespace pmf::color
