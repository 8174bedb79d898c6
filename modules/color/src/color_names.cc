#include "pmf/color/color_names.h"

#include <array>
#include <limits>
#include <span>

#include "pmf/color/color_space.h"
#include "pmf/color/css_colors.h"

namespace pmf::color {
namespace {

struct LabEntry {
  const CssColor* color = nullptr;
  Lab lab;
  bool achromatic = false;  // inside the chroma gate
  bool hued = false;        // chroma >= kHueChroma
};

// CIELAB of every CSS colour, computed once (trivially destructible).
std::span<const LabEntry> LabTable() {
  static const std::array<LabEntry, kNumCssColors> kTable = [] {
    std::array<LabEntry, kNumCssColors> table{};
    const std::span<const CssColor> colors = CssColors();
    for (std::size_t i = 0; i < table.size(); ++i) {
      table[i].color = &colors[i];
      table[i].lab = RgbToLab(colors[i].rgb);
      table[i].achromatic = Chroma(table[i].lab) < kAchromaticChroma;
      table[i].hued = Chroma(table[i].lab) >= kHueChroma;
    }
    return table;
  }();
  return kTable;
}

enum class Candidates { kAll, kAchromatic, kHued };

// The nearest CSS colour by CIEDE2000 among `candidates`.
const CssColor& NearestCssColor(const Lab& lab, Candidates candidates) {
  const CssColor* best = nullptr;
  float best_distance = std::numeric_limits<float>::infinity();
  for (const LabEntry& entry : LabTable()) {
    if (candidates == Candidates::kAchromatic && !entry.achromatic) continue;
    if (candidates == Candidates::kHued && !entry.hued) continue;
    const float distance = DeltaE2000(lab, entry.lab);
    if (distance < best_distance) {
      best_distance = distance;
      best = entry.color;
    }
  }
  return *best;  // the table is never empty and holds entries of each kind
}

}  // namespace

NamedColor NameColor(cv::Vec3b rgb) {
  const Lab lab = RgbToLab(rgb);
  const float chroma = Chroma(lab);
  const CssColor* nearest = &NearestCssColor(
      lab, chroma < kAchromaticChroma ? Candidates::kAchromatic : Candidates::kAll);
  const bool gray_name =
      nearest->family == ColorFamily::kGray || nearest->family == ColorFamily::kBlack;
  if (gray_name && chroma >= kHueChroma) nearest = &NearestCssColor(lab, Candidates::kHued);
  const Hsv hsv = RgbToHsv(rgb);
  NamedColor named;
  named.name = std::string(nearest->name);
  named.family = nearest->family;
  named.rgb = rgb;
  named.hue_deg = hsv.hue_deg;
  named.saturation = hsv.saturation;
  named.value = hsv.value;
  return named;
}

ColorFamily OriginalFamily(float hue_deg, float saturation, float value) {
  // reference.md 3.5, thresholds in percent as the original wrote them.
  const float s = 100.0f * saturation;
  const float v = 100.0f * value;
  if (v <= 18.0f) return ColorFamily::kBlack;
  if (s <= 20.0f && v > 26.0f && v <= 70.0f) return ColorFamily::kGray;
  if (s <= 20.0f && v >= 70.0f) return ColorFamily::kWhite;
  const cv::Vec3b pure_hue = HsvToRgb({hue_deg, 1.0f, 1.0f});
  return NearestCssColor(RgbToLab(pure_hue), Candidates::kAll).family;
}

}  // namespace pmf::color
