#include "pmf/color/scene_light.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "pmf/color/color_space.h"

namespace pmf::color {
namespace {

// The frame is sampled on a grid of about this many pixels: the key and the
// channel norms of a 64 x 64 grid are within ~1 % of the full frame's.
constexpr int kSamples = 4096;
// [linear] a channel at or above this is clipped (sRGB code 250).
constexpr double kClipped = 0.955;
// Minkowski norm of the white-balance estimate (Finlayson and Trezzi).
constexpr double kMinkowskiP = 6.0;
// [linear luminance] floor inside the log of the key: a black pixel has no log.
constexpr double kKeyFloor = 1e-4;

// Rec. 709 / sRGB luminance of linear RGB.
double Luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

// What the estimate needs of the frame's sampled pixels.
struct FrameSamples {
  std::vector<double> luminances;  // [linear] every sample's, for the key and the white point
  std::array<double, 3> norm_sums{0.0, 0.0, 0.0};  // sum of channel^p over unclipped samples
  int unclipped = 0;
};

// The frame's pixels on a grid of about kSamples.
FrameSamples SampleFrame(const cv::Mat& bgr) {
  const double step = std::max(1.0, std::sqrt(static_cast<double>(bgr.total()) / kSamples));
  FrameSamples samples;
  samples.luminances.reserve(kSamples);  // about that many; the grid's edges may add a few
  for (double y = step / 2; y < bgr.rows; y += step) {
    const auto* row = bgr.ptr<cv::Vec3b>(static_cast<int>(y));
    for (double x = step / 2; x < bgr.cols; x += step) {
      const cv::Vec3b pixel = row[static_cast<int>(x)];
      const double r = LinearFromSrgb(pixel[2]), g = LinearFromSrgb(pixel[1]),
                   b = LinearFromSrgb(pixel[0]);
      samples.luminances.push_back(Luminance(r, g, b));
      if (std::max({r, g, b}) >= kClipped) continue;
      samples.norm_sums[0] += std::pow(r, kMinkowskiP);
      samples.norm_sums[1] += std::pow(g, kMinkowskiP);
      samples.norm_sums[2] += std::pow(b, kMinkowskiP);
      ++samples.unclipped;
    }
  }
  return samples;
}

// The key's gain, within max_exposure_gain, and past it while the white
// point allows (SceneLightConfig). Reorders `luminances`.
double ExposureGain(std::vector<double>& luminances, const SceneLightConfig& config) {
  double log_sum = 0.0;
  for (const double luminance : luminances) log_sum += std::log(kKeyFloor + luminance);
  const double key = std::exp(log_sum / static_cast<double>(luminances.size()));
  const double key_gain = config.target_key / key;
  const double gain = std::clamp(key_gain, 1.0, double{config.max_exposure_gain});
  if (key_gain <= gain) return gain;
  // The brightest white_point_share of the samples: where a white in the
  // frame is. Clipped pixels count (a lamp bounds the gain too).
  const auto top =
      luminances.begin() + static_cast<std::ptrdiff_t>(static_cast<double>(luminances.size() - 1) *
                                                       (1.0 - config.white_point_share));
  std::nth_element(luminances.begin(), top, luminances.end());
  const double white_point_gain = *top > 0.0 ? config.white_point_target / *top : 1.0;
  return std::max(gain,
                  std::min({key_gain, white_point_gain, double{config.max_white_point_gain}}));
}

}  // namespace

core::Status SceneLightConfig::Validate() const {
  if (!(target_key > 0.0f && target_key < 1.0f)) {
    return absl::InvalidArgumentError("color light_target_key must be in (0, 1)");
  }
  if (!(max_exposure_gain >= 1.0f && max_exposure_gain <= 16.0f)) {
    return absl::InvalidArgumentError("color light_max_exposure_gain must be in [1, 16]");
  }
  if (!(max_white_balance_gain >= 1.0f && max_white_balance_gain <= 4.0f)) {
    return absl::InvalidArgumentError("color light_max_white_balance_gain must be in [1, 4]");
  }
  if (!(max_white_point_gain >= 1.0f && max_white_point_gain <= 16.0f)) {
    return absl::InvalidArgumentError("color light_max_white_point_gain must be in [1, 16]");
  }
  if (!(white_point_share > 0.0f && white_point_share < 1.0f)) {
    return absl::InvalidArgumentError("color light_white_point_share must be in (0, 1)");
  }
  if (!(white_point_target > 0.0f && white_point_target <= 1.0f)) {
    return absl::InvalidArgumentError("color light_white_point_target must be in (0, 1]");
  }
  return absl::OkStatus();
}

cv::Vec3b SceneLight::Correct(cv::Vec3b rgb) const {
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    out[c] = SrgbFromLinear(std::min(1.0, LinearFromSrgb(rgb[c]) * gain[static_cast<size_t>(c)]));
  }
  return out;
}

SceneLight EstimateSceneLight(const cv::Mat& bgr, const SceneLightConfig& config) {
  SceneLight light;
  if (!config.correct || bgr.empty() || bgr.type() != CV_8UC3) return light;
  FrameSamples samples = SampleFrame(bgr);
  if (samples.luminances.empty()) return light;
  light.exposure_gain = static_cast<float>(ExposureGain(samples.luminances, config));
  std::array<double, 3> illuminant{1.0, 1.0, 1.0};
  if (samples.unclipped > 0) {
    for (size_t c = 0; c < 3; ++c) {
      illuminant[c] = std::pow(samples.norm_sums[c] / samples.unclipped, 1.0 / kMinkowskiP);
    }
  }
  const double mean = (illuminant[0] + illuminant[1] + illuminant[2]) / 3.0;
  for (size_t c = 0; c < 3; ++c) {
    const double balance = illuminant[c] > 0.0 ? mean / illuminant[c] : 1.0;
    const double limit = config.max_white_balance_gain;
    light.gain[c] =
        light.exposure_gain * static_cast<float>(std::clamp(balance, 1.0 / limit, limit));
  }
  return light;
}

}  // namespace pmf::color
