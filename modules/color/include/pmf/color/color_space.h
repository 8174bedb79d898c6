// Colour-space conversions the colour stage needs, in float: 8-bit sRGB ->
// HSV (the hue/saturation/value) and -> CIELAB (where colour names are
// compared), and the CIEDE2000 colour difference.
#pragma once

#include <opencv2/core.hpp>

namespace pmf::color {

struct Hsv {
  float hue_deg = 0.0f;     // [deg] in [0, 360); 0 when the colour has no hue
  float saturation = 0.0f;  // [0, 1] (max - min) / max
  float value = 0.0f;       // [0, 1] max / 255
};

// CIE 1976 L*a*b* under D65 (the sRGB white point).
struct Lab {
  float l = 0.0f;  // [0, 100] lightness L*
  float a = 0.0f;  // green (-) .. red (+)
  float b = 0.0f;  // blue (-) .. yellow (+)
};

// `rgb` is (R, G, B), as everywhere in this module (OpenCV images are BGR).
Hsv RgbToHsv(cv::Vec3b rgb);
cv::Vec3b HsvToRgb(const Hsv& hsv);

// IEC 61966-2-1: an 8-bit sRGB code to linear light in [0, 1] (a table), and
// back, rounded and clipped to [0, 255].
double LinearFromSrgb(unsigned char code);
unsigned char SrgbFromLinear(double linear);

// IEC 61966-2-1 sRGB decoding, the sRGB->XYZ matrix and CIE 15 L*a*b*.
Lab RgbToLab(cv::Vec3b rgb);
// C*ab = sqrt(a*^2 + b*^2): the distance from the neutral (gray) axis.
float Chroma(const Lab& lab);

// CIEDE2000 (CIE 142-2001) with kL = kC = kH = 1, after Sharma, Wu and Dalal,
// "The CIEDE2000 color-difference formula: implementation notes" (2005).
// About 1 is a just-noticeable difference.
float DeltaE2000(const Lab& x, const Lab& y);

}  // namespace pmf::color
