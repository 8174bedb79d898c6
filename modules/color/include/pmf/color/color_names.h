// Naming a colour: the nearest CSS colour name in CIELAB (CIEDE2000) and its
// family, with a chroma gate for the achromatic colours (reference.md 3.5).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "pmf/color/color_family.h"

namespace pmf::color {

struct NamedColor {
  std::string name;  // readable CSS/X11 name with spaces, e.g. "dark slate gray", "firebrick"
  ColorFamily family = ColorFamily::kBlack;
  cv::Vec3b rgb{};          // (R, G, B) representative colour (a cluster: mean of its pixels)
  float hue_deg = 0.0f;     // [deg] in [0, 360) (a cluster: circular mean)
  float saturation = 0.0f;  // [0, 1] (a cluster: mean over its pixels)
  float value = 0.0f;       // [0, 1] (a cluster: mean over its pixels)
  float fraction = 0.0f;    // [0, 1] share of the region's (sampled) pixels; 0 from NameColor
};

// CIELAB chroma C*ab below which a colour is achromatic (named white, gray or
// black by lightness alone). 5 is half the chroma of the palest chromatic CSS
// colour (lavender, C* = 10.4), so every CSS colour still names itself and a
// pixel inside the gate is nearer the gray axis than that palest tint; and it
// is about two just-noticeable differences (dE*ab ~ 2.3, Mahy et al. 1994), wide
// enough for the colour cast and sensor noise a camera puts on gray cloth.
inline constexpr float kAchromaticChroma = 5.0f;

// CIELAB chroma from which a colour that is nearest a gray or black CSS name
// is named by its hue instead: 13 is just above the most chromatic CSS gray
// (dark slate gray, C* = 12.2; slate gray 10.8), so a colour more chromatic
// than every gray the table names is not called one. This is what keeps dark
// but clearly chromatic clothes (navy, dark green, burgundy) and faded blue
// denim (C* ~ 18) out of black and gray: CIEDE2000 alone puts a dark colour
// nearer black, whose lightness it shares, than any hue.
inline constexpr float kHueChroma = 13.0f;

// The name and family of one colour (hue, saturation and value of `rgb`
// itself, fraction 0). The rule, in order:
//  1. CIELAB of `rgb`; C*ab < kAchromaticChroma: the nearest (CIEDE2000) of
//     the CSS colours that are themselves inside the gate (black, the grays,
//     white and its near-neutral tints). For neutral pixels this is a
//     lightness rule: black below L* ~ 25 (sRGB 59, 59, 59), gray up to
//     L* ~ 92 (232, 232, 232), white above: where CIEDE2000 puts a neutral
//     as far from black as from dim gray, and from gainsboro as from white
//     smoke.
//  2. Otherwise the nearest (CIEDE2000) of all CSS colours; the family is that
//     colour's. When that is a gray or black and C*ab >= kHueChroma, the
//     nearest of the CSS colours with at least that chroma instead. Dark but saturated colours stay
//     chromatic: navy (0, 0, 128) has L* = 13 but C* = 80 and is "navy", blue; the original's V <=
//     18% rule says black for anything as dark as (0, 0, 45).
// CIEDE2000 rather than CIE76 because CIE76 over-weights chroma differences of
// saturated colours and under-weights blue hue differences, which moves
// names in the blue/purple and near-neutral regions that matter here.
// The original's "dark" prefix is not needed: the CSS names have their own
// dark variants ("dark blue", "dark slate gray").
NamedColor NameColor(cv::Vec3b rgb);

// The original rule of reference.md 3.5, kept only to measure against: in
// percent, V <= 18 black; S <= 20 and 26 < V <= 70 gray; S <= 20 and V >= 70
// white; otherwise the hue at full saturation and value (the original's
// "fixed S and V", whose values the reference does not give) named by the
// nearest CSS colour. `saturation` and `value` in [0, 1].
ColorFamily OriginalFamily(float hue_deg, float saturation, float value);

}  // namespace pmf::color
