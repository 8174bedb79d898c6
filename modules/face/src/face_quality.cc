#include "pmf/face/face_quality.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace pmf::face {

core::Status QualityConfig::Validate() const {
  if (!(min_face_px >= 0.0f)) return absl::InvalidArgumentError("face min_face_px must be >= 0");
  if (!(min_detector_confidence >= -10.0f && min_detector_confidence <= 10.0f)) {
    return absl::InvalidArgumentError("face min_detector_confidence must be in [-10, 10]");
  }
  if (!(min_sharpness >= 0.0)) return absl::InvalidArgumentError("face min_sharpness must be >= 0");
  return absl::OkStatus();
}

float EyeDistance(const FaceObservation& face) {
  // dlib's 5-point model: points 0, 1 are one eye's corners, 2, 3 the other's.
  const cv::Point2f first = (face.landmarks[0] + face.landmarks[1]) * 0.5f;
  const cv::Point2f second = (face.landmarks[2] + face.landmarks[3]) * 0.5f;
  return static_cast<float>(cv::norm(first - second));
}

double ChipSharpness(const cv::Mat& chip_bgr) {
  if (chip_bgr.empty()) return 0.0;
  cv::Mat grey, laplacian;
  if (chip_bgr.channels() == 3) {
    cv::cvtColor(chip_bgr, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = chip_bgr;
  }
  cv::Laplacian(grey, laplacian, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

Quality AssessQuality(const FaceObservation& face, float detector_confidence,
                      const QualityConfig& config) {
  Quality quality;
  quality.face_px = EyeDistance(face);
  quality.sharpness = ChipSharpness(face.chip);
  std::ostringstream reason;
  if (quality.face_px < config.min_face_px) {
    reason << "face too small: eyes " << quality.face_px << " px apart, need " << config.min_face_px
           << "; ";
  }
  if (detector_confidence < config.min_detector_confidence) {
    reason << "detector confidence " << detector_confidence << " below "
           << config.min_detector_confidence << "; ";
  }
  if (quality.sharpness < config.min_sharpness) {
    reason << "face blurred: sharpness " << quality.sharpness << ", need " << config.min_sharpness
           << "; ";
  }
  quality.reason = reason.str();
  if (!quality.reason.empty()) quality.reason.resize(quality.reason.size() - 2);
  quality.usable = quality.reason.empty();
  return quality;
}

}  // namespace pmf::face
