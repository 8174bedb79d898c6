// Conversions between the project's OpenCV/core types and dlib's (private to
// modules/face: dlib headers stay out of the public ones).
#pragma once

#include <dlib/geometry/rectangle.h>
#include <dlib/matrix.h>
#include <dlib/pixel.h>
#include <opencv2/core.hpp>

#include "pmf/core/person.h"

namespace pmf::face {

// dlib rectangles are inclusive: right = left + width - 1.
dlib::rectangle ToDlibRect(const core::Box& box);
core::Box FromDlibRect(const dlib::rectangle& rect, double scale = 1.0);

// Deep copies, BGR <-> RGB.
dlib::matrix<dlib::rgb_pixel> ToRgbMatrix(const cv::Mat& bgr);
cv::Mat ToBgrMat(const dlib::matrix<dlib::rgb_pixel>& rgb);

}  // namespace pmf::face
