#include "pmf/color/css_colors.h"

#include <array>

namespace pmf::color {

// Families follow the usual CSS colour groups (the W3Schools "colour groups"
// page, which most CSS references copy): pink, purple, red, orange, yellow,
// green, cyan, blue, brown, white, gray; black is split out of gray because a
// robot is asked for "the person in black". Two deliberate departures:
//  - "brown" (a52a2a) and "maroon" (800000), browns in CSS, are dark reds
//    (hue 0 deg, beside "dark red" 8b0000) and the garments nearest to them
//    (burgundy, wine) are called red: listed as reds.
//  - "slate blue", "dark slate blue" and "medium slate blue", purples in
//    CSS, have hue 248 deg: 8 deg from blue (240), 22 or more from every
//    purple (blue violet 271, rebecca purple 270). They are the nearest CSS
//    names to denim and mid-dark navy (e.g. (20, 60, 120) is nearest "dark slate
//    blue"), which a purple family would misreport: listed as blues.
std::span<const CssColor> CssColors() {
  // A function-local static: cv::Vec3b is not a literal type.
  static const std::array<CssColor, kNumCssColors> kCssColors = {{
      // Pinks
      {"pink", {255, 192, 203}, ColorFamily::kPink},
      {"light pink", {255, 182, 193}, ColorFamily::kPink},
      {"hot pink", {255, 105, 180}, ColorFamily::kPink},
      {"deep pink", {255, 20, 147}, ColorFamily::kPink},
      {"pale violet red", {219, 112, 147}, ColorFamily::kPink},
      {"medium violet red", {199, 21, 133}, ColorFamily::kPink},

      // Reds (with brown and maroon; see above)
      {"light salmon", {255, 160, 122}, ColorFamily::kRed},
      {"salmon", {250, 128, 114}, ColorFamily::kRed},
      {"dark salmon", {233, 150, 122}, ColorFamily::kRed},
      {"light coral", {240, 128, 128}, ColorFamily::kRed},
      {"indian red", {205, 92, 92}, ColorFamily::kRed},
      {"crimson", {220, 20, 60}, ColorFamily::kRed},
      {"firebrick", {178, 34, 34}, ColorFamily::kRed},
      {"dark red", {139, 0, 0}, ColorFamily::kRed},
      {"red", {255, 0, 0}, ColorFamily::kRed},
      {"brown", {165, 42, 42}, ColorFamily::kRed},
      {"maroon", {128, 0, 0}, ColorFamily::kRed},

      // Oranges
      {"orange red", {255, 69, 0}, ColorFamily::kOrange},
      {"tomato", {255, 99, 71}, ColorFamily::kOrange},
      {"coral", {255, 127, 80}, ColorFamily::kOrange},
      {"dark orange", {255, 140, 0}, ColorFamily::kOrange},
      {"orange", {255, 165, 0}, ColorFamily::kOrange},

      // Yellows
      {"yellow", {255, 255, 0}, ColorFamily::kYellow},
      {"light yellow", {255, 255, 224}, ColorFamily::kYellow},
      {"lemon chiffon", {255, 250, 205}, ColorFamily::kYellow},
      {"light goldenrod yellow", {250, 250, 210}, ColorFamily::kYellow},
      {"papaya whip", {255, 239, 213}, ColorFamily::kYellow},
      {"moccasin", {255, 228, 181}, ColorFamily::kYellow},
      {"peach puff", {255, 218, 185}, ColorFamily::kYellow},
      {"pale goldenrod", {238, 232, 170}, ColorFamily::kYellow},
      {"khaki", {240, 230, 140}, ColorFamily::kYellow},
      {"dark khaki", {189, 183, 107}, ColorFamily::kYellow},
      {"gold", {255, 215, 0}, ColorFamily::kYellow},

      // Browns
      {"cornsilk", {255, 248, 220}, ColorFamily::kBrown},
      {"blanched almond", {255, 235, 205}, ColorFamily::kBrown},
      {"bisque", {255, 228, 196}, ColorFamily::kBrown},
      {"navajo white", {255, 222, 173}, ColorFamily::kBrown},
      {"wheat", {245, 222, 179}, ColorFamily::kBrown},
      {"burlywood", {222, 184, 135}, ColorFamily::kBrown},
      {"tan", {210, 180, 140}, ColorFamily::kBrown},
      {"rosy brown", {188, 143, 143}, ColorFamily::kBrown},
      {"sandy brown", {244, 164, 96}, ColorFamily::kBrown},
      {"goldenrod", {218, 165, 32}, ColorFamily::kBrown},
      {"dark goldenrod", {184, 134, 11}, ColorFamily::kBrown},
      {"peru", {205, 133, 63}, ColorFamily::kBrown},
      {"chocolate", {210, 105, 30}, ColorFamily::kBrown},
      {"saddle brown", {139, 69, 19}, ColorFamily::kBrown},
      {"sienna", {160, 82, 45}, ColorFamily::kBrown},

      // Greens
      {"green yellow", {173, 255, 47}, ColorFamily::kGreen},
      {"chartreuse", {127, 255, 0}, ColorFamily::kGreen},
      {"lawn green", {124, 252, 0}, ColorFamily::kGreen},
      {"lime", {0, 255, 0}, ColorFamily::kGreen},
      {"lime green", {50, 205, 50}, ColorFamily::kGreen},
      {"pale green", {152, 251, 152}, ColorFamily::kGreen},
      {"light green", {144, 238, 144}, ColorFamily::kGreen},
      {"medium spring green", {0, 250, 154}, ColorFamily::kGreen},
      {"spring green", {0, 255, 127}, ColorFamily::kGreen},
      {"medium sea green", {60, 179, 113}, ColorFamily::kGreen},
      {"sea green", {46, 139, 87}, ColorFamily::kGreen},
      {"forest green", {34, 139, 34}, ColorFamily::kGreen},
      {"green", {0, 128, 0}, ColorFamily::kGreen},
      {"dark green", {0, 100, 0}, ColorFamily::kGreen},
      {"yellow green", {154, 205, 50}, ColorFamily::kGreen},
      {"olive drab", {107, 142, 35}, ColorFamily::kGreen},
      {"olive", {128, 128, 0}, ColorFamily::kGreen},
      {"dark olive green", {85, 107, 47}, ColorFamily::kGreen},
      {"medium aquamarine", {102, 205, 170}, ColorFamily::kGreen},
      {"dark sea green", {143, 188, 143}, ColorFamily::kGreen},
      {"light sea green", {32, 178, 170}, ColorFamily::kGreen},
      {"dark cyan", {0, 139, 139}, ColorFamily::kGreen},
      {"teal", {0, 128, 128}, ColorFamily::kGreen},

      // Cyans
      {"cyan", {0, 255, 255}, ColorFamily::kCyan},
      {"light cyan", {224, 255, 255}, ColorFamily::kCyan},
      {"pale turquoise", {175, 238, 238}, ColorFamily::kCyan},
      {"aquamarine", {127, 255, 212}, ColorFamily::kCyan},
      {"turquoise", {64, 224, 208}, ColorFamily::kCyan},
      {"medium turquoise", {72, 209, 204}, ColorFamily::kCyan},
      {"dark turquoise", {0, 206, 209}, ColorFamily::kCyan},

      // Blues (with the slate blues; see above)
      {"cadet blue", {95, 158, 160}, ColorFamily::kBlue},
      {"steel blue", {70, 130, 180}, ColorFamily::kBlue},
      {"light steel blue", {176, 196, 222}, ColorFamily::kBlue},
      {"light blue", {173, 216, 230}, ColorFamily::kBlue},
      {"powder blue", {176, 224, 230}, ColorFamily::kBlue},
      {"light sky blue", {135, 206, 250}, ColorFamily::kBlue},
      {"sky blue", {135, 206, 235}, ColorFamily::kBlue},
      {"cornflower blue", {100, 149, 237}, ColorFamily::kBlue},
      {"deep sky blue", {0, 191, 255}, ColorFamily::kBlue},
      {"dodger blue", {30, 144, 255}, ColorFamily::kBlue},
      {"royal blue", {65, 105, 225}, ColorFamily::kBlue},
      {"blue", {0, 0, 255}, ColorFamily::kBlue},
      {"medium blue", {0, 0, 205}, ColorFamily::kBlue},
      {"dark blue", {0, 0, 139}, ColorFamily::kBlue},
      {"navy", {0, 0, 128}, ColorFamily::kBlue},
      {"midnight blue", {25, 25, 112}, ColorFamily::kBlue},
      {"slate blue", {106, 90, 205}, ColorFamily::kBlue},
      {"dark slate blue", {72, 61, 139}, ColorFamily::kBlue},
      {"medium slate blue", {123, 104, 238}, ColorFamily::kBlue},

      // Purples
      {"lavender", {230, 230, 250}, ColorFamily::kPurple},
      {"thistle", {216, 191, 216}, ColorFamily::kPurple},
      {"plum", {221, 160, 221}, ColorFamily::kPurple},
      {"violet", {238, 130, 238}, ColorFamily::kPurple},
      {"orchid", {218, 112, 214}, ColorFamily::kPurple},
      {"magenta", {255, 0, 255}, ColorFamily::kPurple},
      {"medium orchid", {186, 85, 211}, ColorFamily::kPurple},
      {"medium purple", {147, 112, 219}, ColorFamily::kPurple},
      {"rebecca purple", {102, 51, 153}, ColorFamily::kPurple},
      {"blue violet", {138, 43, 226}, ColorFamily::kPurple},
      {"dark violet", {148, 0, 211}, ColorFamily::kPurple},
      {"dark orchid", {153, 50, 204}, ColorFamily::kPurple},
      {"dark magenta", {139, 0, 139}, ColorFamily::kPurple},
      {"purple", {128, 0, 128}, ColorFamily::kPurple},
      {"indigo", {75, 0, 130}, ColorFamily::kPurple},

      // Whites
      {"white", {255, 255, 255}, ColorFamily::kWhite},
      {"snow", {255, 250, 250}, ColorFamily::kWhite},
      {"honeydew", {240, 255, 240}, ColorFamily::kWhite},
      {"mint cream", {245, 255, 250}, ColorFamily::kWhite},
      {"azure", {240, 255, 255}, ColorFamily::kWhite},
      {"alice blue", {240, 248, 255}, ColorFamily::kWhite},
      {"ghost white", {248, 248, 255}, ColorFamily::kWhite},
      {"white smoke", {245, 245, 245}, ColorFamily::kWhite},
      {"seashell", {255, 245, 238}, ColorFamily::kWhite},
      {"beige", {245, 245, 220}, ColorFamily::kWhite},
      {"old lace", {253, 245, 230}, ColorFamily::kWhite},
      {"floral white", {255, 250, 240}, ColorFamily::kWhite},
      {"ivory", {255, 255, 240}, ColorFamily::kWhite},
      {"antique white", {250, 235, 215}, ColorFamily::kWhite},
      {"linen", {250, 240, 230}, ColorFamily::kWhite},
      {"lavender blush", {255, 240, 245}, ColorFamily::kWhite},
      {"misty rose", {255, 228, 225}, ColorFamily::kWhite},

      // Grays
      {"gainsboro", {220, 220, 220}, ColorFamily::kGray},
      {"light gray", {211, 211, 211}, ColorFamily::kGray},
      {"silver", {192, 192, 192}, ColorFamily::kGray},
      {"dark gray", {169, 169, 169}, ColorFamily::kGray},
      {"gray", {128, 128, 128}, ColorFamily::kGray},
      {"dim gray", {105, 105, 105}, ColorFamily::kGray},
      {"light slate gray", {119, 136, 153}, ColorFamily::kGray},
      {"slate gray", {112, 128, 144}, ColorFamily::kGray},
      {"dark slate gray", {47, 79, 79}, ColorFamily::kGray},

      // Black
      {"black", {0, 0, 0}, ColorFamily::kBlack},
  }};
  return kCssColors;
}

}  // namespace pmf::color
