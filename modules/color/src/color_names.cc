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
    }
    return table;
  }();
  return kTable;
}

// The nearest CSS colour by CIEDE2000; only gate-inside ones when `achromatic_only`.
const CssColor& NearestCssColor(const Lab& lab, bool achromatic_only) {
  const CssColor* best = nullptr;
  float best_distance = std::numeric_limits<float>::infinity();
  for (const LabEntry& entry : LabTable()) {
    if (achromatic_only && !entry.achromatic) continue;
    const float distance = DeltaE2000(lab, entry.lab);
    if (distance < best_distance) {
      best_distance = distance;
      best = entry.color;
    }
  }
  return *best;  // the table is never empty and holds achromatic entries
}

}  // namespace

NamedColor NameColor(cv::Vec3b rgb) {
  const Lab lab = RgbToLab(rgb);
  const CssColor& nearest = NearestCssColor(lab, Chroma(lab) < kAchromaticChroma);
  const Hsv hsv = RgbToHsv(rgb);
  NamedColor named;
  named.name = std::string(nearest.name);
  named.family = nearest.family;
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
  return NearestCssColor(RgbToLab(pure_hue), /*achromatic_only=*/false).family;
}

}  // namespace pmf::color
