// Where the faces are in a frame. Four ways (reference.md 3.6): the head
// keypoints the pose stage already found (default: no extra network), dlib's
// HOG detector, dlib's CNN (MMOD) detector, OpenCV's Haar cascade.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::face {

struct FaceBox {
  core::Box box;            // [px] in the input image; roughly dlib's HOG box (brows to chin)
  float confidence = 0.0f;  // detector-specific scale, see FaceDetectorConfig
  int person_index = -1;    // which Person it came from, -1 = none
};

struct FaceDetectorConfig {
  // kKeypoints: confidence = mean score of the head keypoints used, [0, 1].
  // kHog: the HOG detector's SVM score (> 0 = detected). kCnn: the MMOD
  // score (> 0 = detected). kHaar: 1 (the cascade gives no score).
  enum class Kind { kKeypoints /* default, cheapest */, kHog, kCnn, kHaar };
  // As a config file spells them; KindName and ParseKind read this table.
  static constexpr std::array<std::pair<Kind, std::string_view>, 4> kKindNames{
      {{Kind::kKeypoints, "keypoints"},
       {Kind::kHog, "hog"},
       {Kind::kCnn, "cnn"},
       {Kind::kHaar, "haar"}}};
  Kind kind = Kind::kKeypoints;
  // A head keypoint counts when its score exceeds this (reference.md 3.1,
  // original: confidence > 0.1). Also used to match detector boxes to people.
  float min_keypoint_score = 0.1f;
  // HOG and CNN: times the image is upsampled x2 before detection, so faces
  // down to ~40 px are found instead of ~80 px. face_recognition's default
  // number_of_times_to_upsample = 1 (the original).
  int upsample = 1;
  // CNN model; empty = core::ModelsDir()/dlib/mmod_human_face_detector.dat.
  std::string cnn_model_path;
  // Haar cascade; empty = Debian opencv-data's haarcascade_frontalface_default.xml.
  std::string haar_cascade_path;
  double haar_scale_factor = 1.3;  // pyramid step (original)
  int haar_min_neighbors = 5;      // overlapping hits needed (original)
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("detector", kind, kKindNames);
    f("detector_min_keypoint_score", min_keypoint_score);
    f("detector_upsample", upsample);
    f("haar_scale_factor", haar_scale_factor);
    f("haar_min_neighbors", haar_min_neighbors);
    f("cnn_model_path", cnn_model_path);
    f("haar_cascade_path", haar_cascade_path);
  }
  core::Status Validate() const;
};

// "keypoints" / "hog" / "cnn" / "haar", as a config file spells them.
std::string_view KindName(FaceDetectorConfig::Kind kind);
core::StatusOr<FaceDetectorConfig::Kind> ParseKind(std::string_view name);

class FaceDetector {
 public:
  virtual ~FaceDetector();
  // Faces in an 8-bit BGR image. `people` are the pose stage's people in the
  // same image: the keypoint detector needs them, the others use them only
  // to fill FaceBox::person_index. INVALID_ARGUMENT for an empty or non-BGR
  // image. Thread-safe.
  virtual core::StatusOr<std::vector<FaceBox>> Detect(const cv::Mat& bgr,
                                                      std::span<const core::Person> people) = 0;
  virtual std::string_view Name() const = 0;
};

core::StatusOr<std::unique_ptr<FaceDetector>> CreateFaceDetector(const FaceDetectorConfig& config);

// The person whose visible head keypoints (nose, eyes, ears with score >
// min_keypoint_score) fall inside `box`: most keypoints inside wins, ties go
// to the one whose nose is nearest the box centre; -1 when nobody has one inside.
int PersonWithHeadIn(const core::Box& box, std::span<const core::Person> people,
                     float min_keypoint_score);

// INVALID_ARGUMENT unless `bgr` is a non-empty 8-bit 3-channel image.
core::Status CheckBgrImage(const cv::Mat& bgr, std::string_view what);

}  // namespace pmf::face
