// The part of a frame SIFT looks at: the person's box, grey, with a mask of
// the pixels whose depth says they are the person (paper 000 section 3.2
// step 3). Shared by model building and identification so both cut alike.
#pragma once

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::target_id {

struct Region {
  cv::Mat gray;  // CV_8UC1 crop of the box
  cv::Mat mask;  // CV_8UC1, 255 = foreground; all 255 without depth
};

// INVALID_ARGUMENT unless `bgr` is non-empty CV_8UC3 (or CV_8UC1 grey) and
// `depth_m` is empty or CV_32F [m] of the same size.
core::Status CheckImages(const cv::Mat& bgr, const cv::Mat& depth_m);

// `bgr`, `depth_m` as CheckImages wants them. `box` is clipped to the image; a zero-size box is the
// whole image. Foreground = depth within `tolerance_m` of `depth_center_m` (non-finite depth is
// background). INVALID_ARGUMENT for an empty or wrongly typed image, a depth of another size or
// type, a box with non-finite or negative extent or one that misses the image.
core::StatusOr<Region> CutRegion(const cv::Mat& bgr, const cv::Mat& depth_m, const core::Box& box,
                                 double depth_center_m, double tolerance_m);

// The region shrunk by `scale` in (0, 1] (INTER_AREA for the image, nearest
// for the mask): the person seen from farther away (paper 3.3).
Region ShrinkRegion(const Region& region, double scale);

}  // namespace pmf::target_id
