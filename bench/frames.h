// Frames the benchmark feeds the pipeline and the server.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pmf::bench {

// A 640x480 frame, as Pepper's head camera gives: centre crop to 4:3, resize.
inline cv::Mat CameraFrame(const cv::Mat& image) {
  const int width = std::min(image.cols, image.rows * 4 / 3);
  const int height = width * 3 / 4;
  const cv::Rect crop((image.cols - width) / 2, (image.rows - height) / 2, width, height);
  cv::Mat frame;
  cv::resize(image(crop), frame, {640, 480}, 0, 0, cv::INTER_AREA);
  return frame;
}

// JPEG at quality 90, what a client sends (encoded before the clock starts).
inline std::string Jpeg(const cv::Mat& bgr) {
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
  return {bytes.begin(), bytes.end()};
}

}  // namespace pmf::bench
