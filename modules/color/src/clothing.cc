#include "pmf/color/clothing.h"

#include <utility>

namespace pmf::color {
namespace {

using RegionFn = std::optional<core::Box> (*)(const core::Person&, cv::Size, float);

core::StatusOr<std::optional<ClothingColors>> Analyze(const cv::Mat& bgr,
                                                      const core::Person& person,
                                                      const ColorConfig& config,
                                                      const SceneLight& light, RegionFn region_of) {
  PMF_RETURN_IF_ERROR(config.Validate());
  // Checked before the region so a bad image is an error even when no region is found.
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("color: image must be a non-empty 8-bit BGR (CV_8UC3) image");
  }
  const std::optional<core::Box> region = region_of(person, bgr.size(), config.min_keypoint_score);
  if (!region) return std::optional<ClothingColors>();
  const cv::Rect pixels = PixelRect(*region, bgr.size());
  if (pixels.empty()) return std::optional<ClothingColors>();
  PMF_ASSIGN_OR_RETURN(std::vector<NamedColor> colors, DominantColors(bgr, pixels, config, light));
  return std::optional<ClothingColors>(ClothingColors{*region, std::move(colors)});
}

}  // namespace

core::StatusOr<std::optional<ClothingColors>> AnalyzeShirt(const cv::Mat& bgr,
                                                           const core::Person& person,
                                                           const ColorConfig& config,
                                                           const SceneLight& light) {
  return Analyze(bgr, person, config, light, &ShirtRegion);
}

core::StatusOr<std::optional<ClothingColors>> AnalyzeTrousers(const cv::Mat& bgr,
                                                              const core::Person& person,
                                                              const ColorConfig& config,
                                                              const SceneLight& light) {
  return Analyze(bgr, person, config, light, &TrouserRegion);
}

}  // namespace pmf::color
