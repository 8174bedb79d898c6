// face-api's sample1.jpg (1920x1200): three women at a bar, labels in
// tests/pose/labels/photos.txt; crops that show one of them alone.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"

namespace pmf::server::testing {

// Empty when the photo is missing (tests then say "run scripts/setup").
inline cv::Mat Sample1() {
  return cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
}

// The left woman alone: her head and shoulders, nobody else's face.
inline cv::Mat LeftWomanAlone(const cv::Mat& sample1) {
  return sample1(cv::Rect(120, 150, 620, 750)).clone();
}
inline cv::Mat MiddleWomanAlone(const cv::Mat& sample1) {
  return sample1(cv::Rect(760, 250, 400, 700)).clone();
}

}  // namespace pmf::server::testing
