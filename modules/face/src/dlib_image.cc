#include "dlib_image.h"

#include <cmath>

namespace pmf::face {

dlib::rectangle ToDlibRect(const core::Box& box) {
  const long left = std::lround(box.x);
  const long top = std::lround(box.y);
  const long right = std::lround(box.x + box.width) - 1;
  const long bottom = std::lround(box.y + box.height) - 1;
  return dlib::rectangle(left, top, right, bottom);
}

core::Box FromDlibRect(const dlib::rectangle& rect, double scale) {
  return {static_cast<float>(rect.left() * scale), static_cast<float>(rect.top() * scale),
          static_cast<float>(rect.width() * scale), static_cast<float>(rect.height() * scale)};
}

dlib::matrix<dlib::rgb_pixel> ToRgbMatrix(const cv::Mat& bgr) {
  dlib::matrix<dlib::rgb_pixel> rgb(bgr.rows, bgr.cols);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) rgb(y, x) = dlib::rgb_pixel(row[x][2], row[x][1], row[x][0]);
  }
  return rgb;
}

cv::Mat ToBgrMat(const dlib::matrix<dlib::rgb_pixel>& rgb) {
  cv::Mat bgr(static_cast<int>(rgb.nr()), static_cast<int>(rgb.nc()), CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const dlib::rgb_pixel& p = rgb(y, x);
      row[x] = cv::Vec3b(p.blue, p.green, p.red);
    }
  }
  return bgr;
}

}  // namespace pmf::face
