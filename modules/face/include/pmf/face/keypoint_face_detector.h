// The face box from the pose stage's head keypoints: no extra network, so it
// costs microseconds where HOG and CNN cost tens to hundreds of milliseconds
// (bench/face_stages.h). One box per person with enough head keypoints.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/face/face_detector.h"

namespace pmf::face {

// The face box of one person, sized like dlib's HOG box so the 5-point
// landmark model (trained on dlib detector boxes) sees what it expects.
// Needs both eyes, or both ears, scoring above `min_keypoint_score`;
// std::nullopt otherwise (a profile face the embedder would not match anyway).
// The box's confidence is the mean score of the keypoints used.
std::optional<FaceBox> FaceBoxFromHead(const core::Person& person, float min_keypoint_score);

class KeypointFaceDetector final : public FaceDetector {
 public:
  explicit KeypointFaceDetector(float min_keypoint_score)
      : min_keypoint_score_(min_keypoint_score) {}
  // The image is only checked (and bounds the boxes); the faces come from `people`.
  core::StatusOr<std::vector<FaceBox>> Detect(const cv::Mat& bgr,
                                              std::span<const core::Person> people) override;
  std::string_view Name() const override { return "keypoints"; }

 private:
  float min_keypoint_score_;
};

}  // namespace pmf::face
