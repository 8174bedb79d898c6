// OpenCV's Haar cascade behind FaceDetector (private to modules/face).
#pragma once

#include <memory>

#include "pmf/face/face_detector.h"

namespace pmf::face {

// Debian opencv-data ships the cascades under /usr/share/opencv4/haarcascades/.
inline constexpr char kDefaultHaarCascade[] =
    "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

core::StatusOr<std::unique_ptr<FaceDetector>> CreateHaarFaceDetector(
    const FaceDetectorConfig& config);

}  // namespace pmf::face
