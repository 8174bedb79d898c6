#include "pmf/color/color_family.h"

namespace pmf::color {

const std::array<ColorFamily, kNumColorFamilies>& AllColorFamilies() {
  static constexpr std::array<ColorFamily, kNumColorFamilies> kAll = {
      ColorFamily::kPink,   ColorFamily::kRed,   ColorFamily::kOrange, ColorFamily::kYellow,
      ColorFamily::kBrown,  ColorFamily::kGreen, ColorFamily::kCyan,   ColorFamily::kBlue,
      ColorFamily::kPurple, ColorFamily::kWhite, ColorFamily::kGray,   ColorFamily::kBlack,
  };
  return kAll;
}

std::string_view FamilyName(ColorFamily family) {
  switch (family) {
    case ColorFamily::kPink:
      return "pink";
    case ColorFamily::kRed:
      return "red";
    case ColorFamily::kOrange:
      return "orange";
    case ColorFamily::kYellow:
      return "yellow";
    case ColorFamily::kBrown:
      return "brown";
    case ColorFamily::kGreen:
      return "green";
    case ColorFamily::kCyan:
      return "cyan";
    case ColorFamily::kBlue:
      return "blue";
    case ColorFamily::kPurple:
      return "purple";
    case ColorFamily::kWhite:
      return "white";
    case ColorFamily::kGray:
      return "gray";
    case ColorFamily::kBlack:
      return "black";
  }
  return "unknown";
}

bool FamilyFromName(std::string_view name, ColorFamily* family) {
  for (const ColorFamily candidate : AllColorFamilies()) {
    if (FamilyName(candidate) == name) {
      *family = candidate;
      return true;
    }
  }
  return false;
}

bool IsAchromatic(ColorFamily family) {
  return family == ColorFamily::kWhite || family == ColorFamily::kGray ||
         family == ColorFamily::kBlack;
}

}  // namespace pmf::color
