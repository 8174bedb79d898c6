// Whether a face observation is good enough to learn or match: a face too
// small or too blurred gives an embedding that drifts away from the person's
// (measured: tests/face/face_quality_measure_test.cc prints the numbers
// below), and an auto-learned
// identity built from it would collect strangers.
#pragma once

#include <string>

#include "pmf/core/status.h"
#include "pmf/face/face_embedder.h"

namespace pmf::face {

struct QualityConfig {
  // [px] eye-to-eye distance in the source image, from the 5-point landmarks
  // (eye centres), not the box side: boxes differ by detector (HOG 216 px,
  // Haar 262 px, CNN 198 px on the same face in sample1), the eyes do not.
  // 24 px eyes = a 60 px HOG box (box side = 2.51 x eye distance, measured).
  // Measured on face-api sample1's three women scaled down: the embedding
  // drifts from the full-size one by <= 0.10 at 37-40 px eyes, <= 0.16 at
  // 26-28 px, 0.15-0.21 at 19-21 px, 0.21-0.32 at 14 px, 0.33-0.47 at 9 px.
  // dlib's johns leave 0.04 between the worst same-person (0.557) and the
  // 0.6 threshold and 0.07 to the nearest stranger (0.666): a face with drift
  // above ~0.2 starts to decide matches by its blur, not by who it is.
  float min_face_px = 24.0f;
  // Detector-specific scale (FaceDetectorConfig); 0 = take whatever the
  // detector returned (each detector already applies its own threshold).
  float min_detector_confidence = 0.0f;
  // Variance of the Laplacian of the grey 150x150 chip. dlib's 55 johns
  // chips: min 25, median 122. Gaussian blur on them: sigma 1 px -> median
  // 23 (drift <= 0.15), sigma 1.5 -> median 11.6 (drift <= 0.25), sigma 2 ->
  // median 6.6 (drift <= 0.34). 10 passes every sharp chip and sigma-1 blur
  // and rejects from about sigma 1.5 on.
  double min_sharpness = 10.0;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_face_px", min_face_px);
    f("min_sharpness", min_sharpness);
    f("min_detector_confidence", min_detector_confidence);
  }
  core::Status Validate() const;
};

struct Quality {
  bool usable = false;
  std::string reason;      // empty when usable, else what failed, with the numbers
  float face_px = 0.0f;    // [px] eye-to-eye distance, as min_face_px
  double sharpness = 0.0;  // variance of the Laplacian of the grey chip
};

// [px] eye-to-eye distance of the observation's landmarks.
float EyeDistance(const FaceObservation& face);
// Variance of the Laplacian (3x3 aperture) of the grey version of `chip_bgr`.
double ChipSharpness(const cv::Mat& chip_bgr);

Quality AssessQuality(const FaceObservation& face, float detector_confidence,
                      const QualityConfig& config);

}  // namespace pmf::face
