#include "region.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace pmf::target_id {
namespace {

core::StatusOr<cv::Rect> ClipBox(const core::Box& box, cv::Size image) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) ||
      !std::isfinite(box.height) || box.width < 0.0f || box.height < 0.0f) {
    return absl::InvalidArgumentError(absl::StrCat("box (", box.x, ", ", box.y, ", ", box.width,
                                                   " x ", box.height, ") is not a box"));
  }
  if (box.width == 0.0f && box.height == 0.0f) return cv::Rect(0, 0, image.width, image.height);
  if (box.width == 0.0f || box.height == 0.0f) {
    return absl::InvalidArgumentError(absl::StrCat("box (", box.x, ", ", box.y, ", ", box.width,
                                                   " x ", box.height, ") has no area"));
  }
  const int x0 = static_cast<int>(std::floor(std::max(box.x, 0.0f)));
  const int y0 = static_cast<int>(std::floor(std::max(box.y, 0.0f)));
  const int x1 = static_cast<int>(std::ceil(std::min<double>(box.x + box.width, image.width)));
  const int y1 = static_cast<int>(std::ceil(std::min<double>(box.y + box.height, image.height)));
  if (x1 - x0 < 1 || y1 - y0 < 1) {
    return absl::InvalidArgumentError(absl::StrCat("box (", box.x, ", ", box.y, ", ", box.width,
                                                   " x ", box.height, ") lies outside the ",
                                                   image.width, "x", image.height, " image"));
  }
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

cv::Mat ForegroundMask(const cv::Mat& depth_m, double center_m, double tolerance_m) {
  cv::Mat mask(depth_m.size(), CV_8UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* depth = depth_m.ptr<float>(r);
    unsigned char* out = mask.ptr<unsigned char>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      // NaN fails the comparison: no stereo match is background.
      out[c] = std::fabs(depth[c] - center_m) <= tolerance_m ? 255 : 0;
    }
  }
  return mask;
}

}  // namespace

core::Status CheckImages(const cv::Mat& bgr, const cv::Mat& depth_m) {
  if (bgr.empty() || (bgr.type() != CV_8UC3 && bgr.type() != CV_8UC1)) {
    return absl::InvalidArgumentError("image must be non-empty 8-bit BGR or grey");
  }
  if (!depth_m.empty() && (depth_m.type() != CV_32FC1 || depth_m.size() != bgr.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth must be CV_32F metres of the image's size ", bgr.cols, "x", bgr.rows,
                     ", got ", depth_m.cols, "x", depth_m.rows, " of type ", depth_m.type()));
  }
  return absl::OkStatus();
}

core::StatusOr<Region> CutRegion(const cv::Mat& bgr, const cv::Mat& depth_m, const core::Box& box,
                                 double depth_center_m, double tolerance_m) {
  PMF_RETURN_IF_ERROR(CheckImages(bgr, depth_m));
  PMF_ASSIGN_OR_RETURN(const cv::Rect rect, ClipBox(box, bgr.size()));
  Region region;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr(rect), region.gray, cv::COLOR_BGR2GRAY);
  } else {
    region.gray = bgr(rect).clone();
  }
  if (depth_m.empty()) {
    region.mask = cv::Mat(rect.size(), CV_8UC1, cv::Scalar(255));
  } else {
    region.mask = ForegroundMask(depth_m(rect), depth_center_m, tolerance_m);
  }
  return region;
}

Region ShrinkRegion(const Region& region, double scale) {
  if (scale >= 1.0) return region;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(region.gray.cols * scale))),
                      std::max(1, static_cast<int>(std::lround(region.gray.rows * scale))));
  Region shrunk;
  cv::resize(region.gray, shrunk.gray, size, 0, 0, cv::INTER_AREA);
  cv::resize(region.mask, shrunk.mask, size, 0, 0, cv::INTER_NEAREST);
  return shrunk;
}

}  // namespace pmf::target_id
