#include "stereo_images.h"

#include <opencv2/imgproc.hpp>

namespace pmf::follow::internal {

std::string SizeText(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

core::Status CheckImage(const cv::Mat& image, std::string_view what) {
  if (image.empty()) return absl::InvalidArgumentError(std::string(what) + " image is empty");
  if (image.dims != 2 || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3)) {
    return absl::InvalidArgumentError(std::string(what) +
                                      " image must be 8-bit grey or BGR, got OpenCV type " +
                                      cv::typeToString(image.type()));
  }
  return absl::OkStatus();
}

core::Status CheckPair(const cv::Mat& left, const cv::Mat& right) {
  PMF_RETURN_IF_ERROR(CheckImage(left, "left"));
  PMF_RETURN_IF_ERROR(CheckImage(right, "right"));
  if (left.size() != right.size()) {
    return absl::InvalidArgumentError("left image is " + SizeText(left.size()) +
                                      " but right image is " + SizeText(right.size()));
  }
  return absl::OkStatus();
}

core::Status CheckCalibratedSize(const cv::Mat& left, cv::Size calibrated) {
  if (left.size() != calibrated) {
    return absl::InvalidArgumentError("images are " + SizeText(left.size()) +
                                      " but the stereo calibration is for " + SizeText(calibrated));
  }
  return absl::OkStatus();
}

cv::Mat ToGray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace pmf::follow::internal
