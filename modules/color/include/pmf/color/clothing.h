// The colour stage as the pipeline calls it: a person's shirt or trouser
// region and its dominant colours (reference.md 3.5).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/color/clothing_region.h"
#include "pmf/color/color_names.h"
#include "pmf/color/dominant_colors.h"
#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::color {

struct ClothingColors {
  core::Box roi;                   // [px] the region clustered, clipped to the image
  std::vector<NamedColor> colors;  // dominant first
};

// The region (ShirtRegion / TrouserRegion with config.min_keypoint_score) and
// its DominantColors under the frame's `light` (EstimateSceneLight once per
// frame; the default leaves colours as they are). nullopt when the keypoints for the region are not
// seen or it is too small; InvalidArgument for a bad image or config.
core::StatusOr<std::optional<ClothingColors>> AnalyzeShirt(const cv::Mat& bgr,
                                                           const core::Person& person,
                                                           const ColorConfig& config,
                                                           const SceneLight& light = {});
core::StatusOr<std::optional<ClothingColors>> AnalyzeTrousers(const cv::Mat& bgr,
                                                              const core::Person& person,
                                                              const ColorConfig& config,
                                                              const SceneLight& light = {});

}  // namespace pmf::color
