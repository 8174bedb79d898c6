// The CSS named colours (CSS Color Module Level 4, section 6.1: the X11 names
// with CSS's values) with the colour family each belongs to.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

#include <opencv2/core.hpp>

#include "pmf/color/color_family.h"

namespace pmf::color {

struct CssColor {
  std::string_view name;  // readable, with spaces: "dark slate gray"
  cv::Vec3b rgb;          // (R, G, B)
  ColorFamily family;
};

// The distinct CSS colours: the 148 keywords less the 7 "grey" spellings (same
// values as "gray") and "aqua"/"fuchsia" (same as "cyan"/"magenta").
inline constexpr std::size_t kNumCssColors = 139;

std::span<const CssColor> CssColors();

}  // namespace pmf::color
