// Synthetic colour patches for the colour tests: flat colours with mild
// Gaussian pixel noise, as a camera would see a plain piece of cloth.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace pmf::color::testing {

struct Stripe {
  cv::Vec3b rgb;  // (R, G, B)
  float share;    // [0, 1] of the patch rows
};

// [8-bit levels] sensor noise of a decent camera in good light.
inline constexpr double kMildNoiseSigma = 6.0;

// A `size` BGR patch of horizontal stripes (top to bottom, shares summing to
// 1) plus N(0, noise_sigma) noise per channel from a fixed-seed generator.
cv::Mat StripedPatch(const std::vector<Stripe>& stripes, cv::Size size, double noise_sigma,
                     unsigned seed = 7);
cv::Mat FlatPatch(cv::Vec3b rgb, cv::Size size, double noise_sigma, unsigned seed = 7);

}  // namespace pmf::color::testing
