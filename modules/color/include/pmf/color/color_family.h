// The twelve colour families a clothing colour is reported in (reference.md
// 3.5): the usual CSS colour groups, with black split out of gray.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace pmf::color {

enum class ColorFamily {
  kPink,
  kRed,
  kOrange,
  kYellow,
  kBrown,
  kGreen,
  kCyan,
  kBlue,
  kPurple,
  kWhite,
  kGray,
  kBlack,
};

inline constexpr std::size_t kNumColorFamilies = 12;

// "pink", "red", ..., "black": the names used on the wire and in labels.
std::string_view FamilyName(ColorFamily family);
// Inverse of FamilyName; false for an unknown name.
bool FamilyFromName(std::string_view name, ColorFamily* family);
// All families in enum order, for range-for loops.
const std::array<ColorFamily, kNumColorFamilies>& AllColorFamilies();
// White, gray and black: the families with no hue.
bool IsAchromatic(ColorFamily family);

}  // namespace pmf::color
