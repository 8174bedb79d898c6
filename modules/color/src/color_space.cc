#include "pmf/color/color_space.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace pmf::color {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double Radians(double degrees) { return degrees / kDegPerRad; }

// IEC 61966-2-1: 8-bit sRGB -> linear light in [0, 1].
double DecodeSrgb(unsigned char code) {
  const double c = code / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// CIE 15: the cube root with its linear segment near black.
double LabF(double t) {
  constexpr double kDelta = 6.0 / 29.0;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0;
}

// Hue angle in [0, 360) degrees of (a, b); 0 for the origin (Sharma's note 1).
double HueDeg(double a, double b) {
  if (a == 0.0 && b == 0.0) return 0.0;
  const double h = std::atan2(b, a) * kDegPerRad;
  return h < 0.0 ? h + 360.0 : h;
}

// sqrt(C^7 / (C^7 + 25^7)): CIEDE2000's chroma weight for the a* rescale and rotation.
double Chroma7Ratio(double chroma) {
  const double c7 = std::pow(chroma, 7.0);
  return std::sqrt(c7 / (c7 + 6103515625.0));  // 25^7
}

}  // namespace

double LinearFromSrgb(unsigned char code) {
  static const std::array<double, 256> kTable = [] {
    std::array<double, 256> table{};
    for (int i = 0; i < 256; ++i)
      table[static_cast<std::size_t>(i)] = DecodeSrgb(static_cast<unsigned char>(i));
    return table;
  }();
  return kTable[code];
}

unsigned char SrgbFromLinear(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  const double encoded = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(255.0 * encoded));
}

Hsv RgbToHsv(cv::Vec3b rgb) {
  const float r = rgb[0] / 255.0f;
  const float g = rgb[1] / 255.0f;
  const float b = rgb[2] / 255.0f;
  const float max = std::max({r, g, b});
  const float min = std::min({r, g, b});
  const float chroma = max - min;
  Hsv hsv;
  hsv.value = max;
  hsv.saturation = max > 0.0f ? chroma / max : 0.0f;
  if (chroma <= 0.0f) return hsv;
  float sector;  // hue / 60 deg
  if (max == r) {
    sector = (g - b) / chroma;
  } else if (max == g) {
    sector = (b - r) / chroma + 2.0f;
  } else {
    sector = (r - g) / chroma + 4.0f;
  }
  float hue = 60.0f * sector;
  if (hue < 0.0f) hue += 360.0f;
  hsv.hue_deg = hue >= 360.0f ? 0.0f : hue;
  return hsv;
}

cv::Vec3b HsvToRgb(const Hsv& hsv) {
  const float hue = std::fmod(std::fmod(hsv.hue_deg, 360.0f) + 360.0f, 360.0f);
  const float v = std::clamp(hsv.value, 0.0f, 1.0f);
  const float chroma = v * std::clamp(hsv.saturation, 0.0f, 1.0f);
  const float sector = hue / 60.0f;
  const float x = chroma * (1.0f - std::fabs(std::fmod(sector, 2.0f) - 1.0f));
  float r = 0.0f, g = 0.0f, b = 0.0f;
  switch (static_cast<int>(sector)) {
    case 0:
      r = chroma, g = x;
      break;
    case 1:
      r = x, g = chroma;
      break;
    case 2:
      g = chroma, b = x;
      break;
    case 3:
      g = x, b = chroma;
      break;
    case 4:
      r = x, b = chroma;
      break;
    default:
      r = chroma, b = x;
      break;
  }
  const float m = v - chroma;
  auto to_byte = [m](float c) {
    return static_cast<unsigned char>(std::lround(std::clamp(c + m, 0.0f, 1.0f) * 255.0f));
  };
  return {to_byte(r), to_byte(g), to_byte(b)};
}

Lab RgbToLab(cv::Vec3b rgb) {
  const double r = DecodeSrgb(rgb[0]);
  const double g = DecodeSrgb(rgb[1]);
  const double b = DecodeSrgb(rgb[2]);
  // sRGB (D65) -> XYZ, IEC 61966-2-1; divided by the D65 white (0.95047, 1, 1.08883).
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  const double fx = LabF(x);
  const double fy = LabF(y);
  const double fz = LabF(z);
  return {static_cast<float>(116.0 * fy - 16.0), static_cast<float>(500.0 * (fx - fy)),
          static_cast<float>(200.0 * (fy - fz))};
}

float Chroma(const Lab& lab) { return std::hypot(lab.a, lab.b); }

float DeltaE2000(const Lab& x, const Lab& y) {
  // Sharma et al. (2005), equation numbers as there.
  const double mean_c = (std::hypot(x.a, x.b) + std::hypot(y.a, y.b)) / 2.0;
  const double g = 0.5 * (1.0 - Chroma7Ratio(mean_c));                              // (4)
  const double a1 = (1.0 + g) * x.a, a2 = (1.0 + g) * y.a;                          // (5)
  const double c1 = std::hypot(a1, double{x.b}), c2 = std::hypot(a2, double{y.b});  // (6)
  const double h1 = HueDeg(a1, x.b), h2 = HueDeg(a2, y.b);                          // (7)

  const double delta_l = y.l - x.l;  // (8)
  const double delta_c = c2 - c1;    // (9)
  double delta_h_deg = 0.0;          // (10)
  if (c1 * c2 != 0.0) {
    delta_h_deg = h2 - h1;
    if (delta_h_deg > 180.0) delta_h_deg -= 360.0;
    if (delta_h_deg < -180.0) delta_h_deg += 360.0;
  }
  const double delta_h = 2.0 * std::sqrt(c1 * c2) * std::sin(Radians(delta_h_deg / 2.0));  // (11)

  const double mean_l = (x.l + y.l) / 2.0;  // (12)
  const double mean_cp = (c1 + c2) / 2.0;   // (13)
  double mean_h = h1 + h2;                  // (14)
  if (c1 * c2 != 0.0) {
    if (std::fabs(h1 - h2) <= 180.0) {
      mean_h /= 2.0;
    } else {
      mean_h = mean_h < 360.0 ? (mean_h + 360.0) / 2.0 : (mean_h - 360.0) / 2.0;
    }
  }
  const double t = 1.0 - 0.17 * std::cos(Radians(mean_h - 30.0)) +
                   0.24 * std::cos(Radians(2.0 * mean_h)) +
                   0.32 * std::cos(Radians(3.0 * mean_h + 6.0)) -
                   0.20 * std::cos(Radians(4.0 * mean_h - 63.0));                       // (15)
  const double delta_theta = 30.0 * std::exp(-std::pow((mean_h - 275.0) / 25.0, 2.0));  // (16)
  const double r_c = 2.0 * Chroma7Ratio(mean_cp);                                       // (17)
  const double l50 = (mean_l - 50.0) * (mean_l - 50.0);
  const double s_l = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);    // (18)
  const double s_c = 1.0 + 0.045 * mean_cp;                        // (19)
  const double s_h = 1.0 + 0.015 * mean_cp * t;                    // (20)
  const double r_t = -std::sin(Radians(2.0 * delta_theta)) * r_c;  // (21)

  const double dl = delta_l / s_l, dc = delta_c / s_c, dh = delta_h / s_h;
  return static_cast<float>(std::sqrt(dl * dl + dc * dc + dh * dh + r_t * dc * dh));  // (22)
}

}  // namespace pmf::color
