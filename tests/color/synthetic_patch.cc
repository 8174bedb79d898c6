#include "synthetic_patch.h"

#include <algorithm>
#include <cmath>

namespace pmf::color::testing {

cv::Mat StripedPatch(const std::vector<Stripe>& stripes, cv::Size size, double noise_sigma,
                     unsigned seed) {
  cv::Mat patch(size, CV_16SC3, cv::Scalar::all(0));
  int row = 0;
  float cumulative = 0.0f;
  for (const Stripe& stripe : stripes) {
    cumulative += stripe.share;
    const int end = std::min(size.height, static_cast<int>(std::lround(cumulative * size.height)));
    if (end > row) {
      patch.rowRange(row, end).setTo(cv::Scalar(stripe.rgb[2], stripe.rgb[1], stripe.rgb[0]));
    }
    row = std::max(row, end);
  }
  if (noise_sigma > 0.0) {
    cv::Mat noise(size, CV_16SC3);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(noise_sigma));
    patch += noise;
  }
  cv::Mat bgr;
  patch.convertTo(bgr, CV_8UC3);  // saturates to [0, 255]
  return bgr;
}

cv::Mat FlatPatch(cv::Vec3b rgb, cv::Size size, double noise_sigma, unsigned seed) {
  return StripedPatch({{rgb, 1.0f}}, size, noise_sigma, seed);
}

}  // namespace pmf::color::testing
