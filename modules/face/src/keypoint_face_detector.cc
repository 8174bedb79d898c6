#include "pmf/face/keypoint_face_detector.h"

#include <algorithm>

namespace pmf::face {
namespace {

using core::KeypointId;

// dlib's HOG box relative to MoveNet's keypoints, measured on the 19 HOG
// faces of face-api sample1-6 with both eyes seen (tests/face/
// face_detectors_photo_test.cc, KeypointBoxFitTest, prints the fit): box side
// 2.51 x the eye-to-eye distance, box centre 0.55 x it below the eye
// midpoint, ears 2.24 x as far apart as the eyes. With these the keypoint box
// overlaps the HOG box with a mean IoU of 0.77.
constexpr float kSidePerEyeDistance = 2.5f;
constexpr float kCentreBelowEyes = 0.55f;
// With the ears the head's size is known when an eye is hidden or the eyes
// are foreshortened by a turn of the head.
constexpr float kEarsPerEyeDistance = 2.25f;

}  // namespace

std::optional<FaceBox> FaceBoxFromHead(const core::Person& person, float min_keypoint_score) {
  const auto seen = [&](KeypointId id) { return person.at(id).score > min_keypoint_score; };
  const core::Keypoint& left_eye = person.at(KeypointId::kLeftEye);
  const core::Keypoint& right_eye = person.at(KeypointId::kRightEye);
  const core::Keypoint& left_ear = person.at(KeypointId::kLeftEar);
  const core::Keypoint& right_ear = person.at(KeypointId::kRightEar);
  const bool eyes = seen(KeypointId::kLeftEye) && seen(KeypointId::kRightEye);
  const bool ears = seen(KeypointId::kLeftEar) && seen(KeypointId::kRightEar);
  if (!eyes && !ears) return std::nullopt;

  float eye_distance = 0.0f, score_sum = 0.0f;
  int used = 0;
  cv::Point2f centre;
  if (eyes) {
    eye_distance = static_cast<float>(core::KeypointDistance(left_eye, right_eye));
    centre = {(left_eye.x + right_eye.x) * 0.5f, (left_eye.y + right_eye.y) * 0.5f};
    score_sum += left_eye.score + right_eye.score;
    used += 2;
  }
  if (ears) {
    eye_distance =
        std::max(eye_distance, static_cast<float>(core::KeypointDistance(left_ear, right_ear)) /
                                   kEarsPerEyeDistance);
    // The eyes sit about level with the ears; their midpoint stands in for the eyes'.
    if (!eyes) centre = {(left_ear.x + right_ear.x) * 0.5f, (left_ear.y + right_ear.y) * 0.5f};
    score_sum += left_ear.score + right_ear.score;
    used += 2;
  }
  if (seen(KeypointId::kNose)) {
    score_sum += person.at(KeypointId::kNose).score;
    ++used;
  }
  if (!(eye_distance > 0.0f)) return std::nullopt;
  const float side = kSidePerEyeDistance * eye_distance;
  centre.y += kCentreBelowEyes * eye_distance;
  FaceBox face;
  face.box = {centre.x - side * 0.5f, centre.y - side * 0.5f, side, side};
  face.confidence = score_sum / static_cast<float>(used);
  return face;
}

core::StatusOr<std::vector<FaceBox>> KeypointFaceDetector::Detect(
    const cv::Mat& bgr, std::span<const core::Person> people) {
  PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "keypoint face detection"));
  std::vector<FaceBox> faces;
  for (std::size_t i = 0; i < people.size(); ++i) {
    std::optional<FaceBox> face = FaceBoxFromHead(people[i], min_keypoint_score_);
    if (!face) continue;
    const core::Box& box = face->box;
    // A box wholly outside the frame has nothing to embed.
    if (box.x + box.width <= 0 || box.y + box.height <= 0 || box.x >= bgr.cols ||
        box.y >= bgr.rows) {
      continue;
    }
    face->person_index = static_cast<int>(i);
    faces.push_back(*face);
  }
  return faces;
}

}  // namespace pmf::face
