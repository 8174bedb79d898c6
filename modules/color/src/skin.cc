#include "pmf/color/skin.h"

namespace pmf::color {

bool LooksLikeSkin(cv::Vec3b rgb) {
  const double r = rgb[0], g = rgb[1], b = rgb[2];
  // ITU-R BT.601 full-range YCbCr, as OpenCV's COLOR_RGB2YCrCb.
  const double y = 0.299 * r + 0.587 * g + 0.114 * b;
  const double cr = (r - y) * 0.713 + 128.0;
  const double cb = (b - y) * 0.564 + 128.0;
  return y >= 40.0 && cr >= 133.0 && cr <= 173.0 && cb >= 77.0 && cb <= 127.0;
}

}  // namespace pmf::color
