// The image checks StereoDepth and CalibrateStereo share (private to
// modules/follow), so both refuse bad images with the same messages.
#pragma once

#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::follow::internal {

std::string SizeText(cv::Size size);  // "640x480"
// 8-bit grey or BGR, non-empty; INVALID_ARGUMENT naming `what` otherwise.
core::Status CheckImage(const cv::Mat& image, std::string_view what);
// Both images valid and of one size.
core::Status CheckPair(const cv::Mat& left, const cv::Mat& right);
core::Status CheckCalibratedSize(const cv::Mat& left, cv::Size calibrated);
// Matching on grey: colour adds little for three times the cost.
cv::Mat ToGray(const cv::Mat& image);

}  // namespace pmf::follow::internal
