// dlib's two face detectors behind FaceDetector (private to modules/face).
#pragma once

#include <memory>

#include "pmf/face/face_detector.h"

namespace pmf::face {

// dlib::get_frontal_face_detector(): HOG features + linear SVM, 5 poses.
core::StatusOr<std::unique_ptr<FaceDetector>> CreateHogFaceDetector(
    const FaceDetectorConfig& config);
// dlib's MMOD CNN (mmod_human_face_detector.dat): slower, finds turned faces.
core::StatusOr<std::unique_ptr<FaceDetector>> CreateCnnFaceDetector(
    const FaceDetectorConfig& config);

}  // namespace pmf::face
