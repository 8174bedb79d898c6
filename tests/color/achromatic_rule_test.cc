// Measures the original black/white/gray rule (reference.md 3.5, "does not
// give expected result") against NameColor's CIELAB rule on labelled
// synthetic patches, and prints the comparison.
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/color/color_names.h"
#include "pmf/color/dominant_colors.h"
#include "synthetic_patch.h"

namespace pmf::color {
namespace {

struct LabelledPatch {
  cv::Vec3b rgb;
  ColorFamily truth;  // what a person calls it; white vs gray as the CSS groups
  const char* what;
  bool hard = false;  // a borderline case the new rule can miss, kept to be measured
};

const std::vector<LabelledPatch>& LabelledPatches() {
  using F = ColorFamily;
  static const std::vector<LabelledPatch> kPatches = {
      // Neutrals, dark to light.
      {{0, 0, 0}, F::kBlack, "black"},
      {{20, 20, 20}, F::kBlack, "black jeans"},
      {{25, 25, 40}, F::kBlack, "blue-black"},
      {{30, 30, 35}, F::kBlack, "black jacket"},
      {{35, 30, 28}, F::kBlack, "black wool"},
      {{40, 40, 40}, F::kBlack, "(40, 40, 40)"},
      {{50, 50, 50}, F::kBlack, "faded black"},
      {{64, 64, 64}, F::kGray, "dark charcoal"},
      {{75, 75, 78}, F::kGray, "charcoal"},
      {{90, 90, 90}, F::kGray, "dark gray"},
      {{105, 105, 105}, F::kGray, "dim gray"},
      {{128, 128, 128}, F::kGray, "(128, 128, 128)"},
      {{130, 128, 120}, F::kGray, "warm gray"},
      {{120, 125, 135}, F::kGray, "cool gray"},
      {{150, 150, 150}, F::kGray, "heather gray"},
      {{169, 169, 169}, F::kGray, "dark gray (CSS)"},
      {{192, 192, 192}, F::kGray, "silver"},
      {{200, 200, 200}, F::kGray, "light gray"},
      {{238, 238, 242}, F::kWhite, "white, cool light"},
      {{240, 240, 235}, F::kWhite, "white, warm light"},
      {{245, 245, 245}, F::kWhite, "(245, 245, 245)"},
      {{250, 248, 240}, F::kWhite, "off-white"},
      {{255, 255, 255}, F::kWhite, "white"},
      // Dark but saturated.
      {{0, 0, 44}, F::kBlue, "deep navy (V 17%)"},
      {{0, 0, 128}, F::kBlue, "navy"},
      {{20, 30, 70}, F::kBlue, "navy uniform"},
      // Few CSS names are this dark: clean it is nearest "dark green" (dE 20),
      // with noise "dark slate gray".
      {{0, 40, 0}, F::kGreen, "very dark green (V 16%)", /*hard=*/true},
      {{120, 20, 35}, F::kRed, "burgundy"},
      // Pale tints (S <= 20%).
      {{230, 230, 250}, F::kPurple, "lavender"},
      // Between "pink" and "misty rose" / "lavender blush", which CSS files
      // under whites; noise clipped at 255 tips it to the latter.
      {{255, 215, 225}, F::kPink, "pale pink", /*hard=*/true},
      {{200, 220, 245}, F::kBlue, "pale blue shirt"},
      {{255, 250, 205}, F::kYellow, "lemon chiffon"},
      // Families a pure hue can never be.
      {{139, 69, 19}, F::kBrown, "saddle brown"},
      {{100, 60, 40}, F::kBrown, "brown corduroy"},
      {{195, 176, 145}, F::kBrown, "khaki trousers"},
      {{255, 192, 203}, F::kPink, "pink"},
      // CSS calls (210, 105, 30) "chocolate", a brown; this pumpkin is nearest to it.
      {{230, 120, 40}, F::kOrange, "pumpkin", /*hard=*/true},
  };
  return kPatches;
}

using Confusion = std::array<std::array<int, kNumColorFamilies>, kNumColorFamilies>;

struct Outcome {
  ColorFamily original;
  ColorFamily fixed;
};

// Family of the dominant colour of a 48 x 48 patch by both rules.
Outcome Classify(const LabelledPatch& patch, double noise_sigma) {
  const cv::Mat image = testing::FlatPatch(patch.rgb, {48, 48}, noise_sigma);
  const auto colors = DominantColors(image, {0, 0, image.cols, image.rows}, ColorConfig{});
  EXPECT_TRUE(colors.ok() && !colors->empty()) << patch.what;
  if (!colors.ok() || colors->empty()) return {ColorFamily::kBlack, ColorFamily::kBlack};
  const NamedColor& c = colors->front();
  return {OriginalFamily(c.hue_deg, c.saturation, c.value), c.family};
}

std::string Short(ColorFamily family) { return std::string(FamilyName(family)).substr(0, 4); }

void PrintConfusion(const char* title, const Confusion& confusion) {
  std::printf("%s (rows: truth, columns: answer)\n       ", title);
  for (const ColorFamily f : AllColorFamilies()) std::printf("%5s", Short(f).c_str());
  std::printf("\n");
  for (const ColorFamily truth : AllColorFamilies()) {
    const auto& row = confusion[static_cast<int>(truth)];
    int total = 0;
    for (const int n : row) total += n;
    if (total == 0) continue;
    std::printf("  %-5s", Short(truth).c_str());
    for (const int n : row) n ? std::printf("%5d", n) : std::printf("%5s", ".");
    std::printf("\n");
  }
}

TEST(AchromaticRuleTest, NewRuleBeatsTheOriginalOnLabelledPatches) {
  const std::vector<LabelledPatch>& patches = LabelledPatches();
  std::printf("%-26s %-16s | original: clean noisy | new: clean noisy\n", "patch", "truth");
  int original_right[2] = {0, 0}, new_right[2] = {0, 0};
  Confusion original_confusion{}, new_confusion{};
  for (const LabelledPatch& patch : patches) {
    const Outcome clean = Classify(patch, /*noise_sigma=*/0.0);
    const Outcome noisy = Classify(patch, testing::kMildNoiseSigma);
    auto mark = [&](ColorFamily answer) {
      return (answer == patch.truth ? "  " : "X ") + std::string(FamilyName(answer));
    };
    std::printf("%-26s %-16s | %-8s %-8s | %-8s %-8s\n", patch.what,
                std::string(FamilyName(patch.truth)).c_str(), mark(clean.original).c_str(),
                mark(noisy.original).c_str(), mark(clean.fixed).c_str(), mark(noisy.fixed).c_str());
    original_right[0] += clean.original == patch.truth;
    original_right[1] += noisy.original == patch.truth;
    new_right[0] += clean.fixed == patch.truth;
    new_right[1] += noisy.fixed == patch.truth;
    ++original_confusion[static_cast<int>(patch.truth)][static_cast<int>(noisy.original)];
    ++new_confusion[static_cast<int>(patch.truth)][static_cast<int>(noisy.fixed)];
    if (!patch.hard) {
      EXPECT_EQ(clean.fixed, patch.truth) << patch.what;
      EXPECT_EQ(noisy.fixed, patch.truth) << patch.what << " (noisy)";
    }
  }
  const int n = static_cast<int>(patches.size());
  std::printf("accuracy on %d patches: original %d (clean) %d (noise sigma %.0f); new %d / %d\n", n,
              original_right[0], original_right[1], testing::kMildNoiseSigma, new_right[0],
              new_right[1]);
  PrintConfusion("original rule, noisy", original_confusion);
  PrintConfusion("new rule, noisy", new_confusion);
  EXPECT_GT(new_right[1], original_right[1]);
}

}  // namespace
}  // namespace pmf::color
