#include "pmf/face/face_detector.h"

#include <cmath>
#include <limits>
#include <string>

#include "dlib_face_detectors.h"
#include "haar_face_detector.h"
#include "pmf/core/spellings.h"
#include "pmf/face/keypoint_face_detector.h"

namespace pmf::face {
namespace {

constexpr core::KeypointId kHeadKeypoints[] = {
    core::KeypointId::kNose,    core::KeypointId::kLeftEye,  core::KeypointId::kRightEye,
    core::KeypointId::kLeftEar, core::KeypointId::kRightEar,
};

bool Contains(const core::Box& box, const core::Keypoint& point) {
  return point.x >= box.x && point.x <= box.x + box.width && point.y >= box.y &&
         point.y <= box.y + box.height;
}

}  // namespace

FaceDetector::~FaceDetector() = default;

core::Status FaceDetectorConfig::Validate() const {
  if (kind != Kind::kKeypoints && kind != Kind::kHog && kind != Kind::kCnn && kind != Kind::kHaar) {
    return absl::InvalidArgumentError("face detector kind must be keypoints, hog, cnn or haar");
  }
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("face min_keypoint_score must be in [0, 1)");
  }
  // Each x2 upsampling quadruples the pixels: 3 turns a 640x480 frame into 5120x3840.
  if (upsample < 0 || upsample > 2) {
    return absl::InvalidArgumentError("face upsample must be 0, 1 or 2, got " +
                                      std::to_string(upsample));
  }
  if (!(haar_scale_factor > 1.0 && haar_scale_factor <= 2.0)) {
    return absl::InvalidArgumentError("face haar_scale_factor must be in (1, 2]");
  }
  if (haar_min_neighbors < 0) {
    return absl::InvalidArgumentError("face haar_min_neighbors must be >= 0");
  }
  return absl::OkStatus();
}

std::string_view KindName(FaceDetectorConfig::Kind kind) {
  return core::SpellingOf(FaceDetectorConfig::kKindNames, kind, "unknown");
}

core::StatusOr<FaceDetectorConfig::Kind> ParseKind(std::string_view name) {
  if (const auto kind = core::FromSpelling(FaceDetectorConfig::kKindNames, name)) return *kind;
  return absl::InvalidArgumentError(
      "face detector must be \"keypoints\", \"hog\", \"cnn\" or \"haar\", got \"" +
      std::string(name) + "\"");
}

core::StatusOr<std::unique_ptr<FaceDetector>> CreateFaceDetector(const FaceDetectorConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  switch (config.kind) {
    case FaceDetectorConfig::Kind::kKeypoints:
      return std::unique_ptr<FaceDetector>(new KeypointFaceDetector(config.min_keypoint_score));
    case FaceDetectorConfig::Kind::kHog:
      return CreateHogFaceDetector(config);
    case FaceDetectorConfig::Kind::kCnn:
      return CreateCnnFaceDetector(config);
    case FaceDetectorConfig::Kind::kHaar:
      return CreateHaarFaceDetector(config);
  }
  return absl::InvalidArgumentError("unknown face detector kind");
}

int PersonWithHeadIn(const core::Box& box, std::span<const core::Person> people,
                     float min_keypoint_score) {
  const float centre_x = box.x + box.width * 0.5f;
  const float centre_y = box.y + box.height * 0.5f;
  int best = -1, best_inside = 0;
  float best_distance = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < people.size(); ++i) {
    int inside = 0;
    for (const core::KeypointId id : kHeadKeypoints) {
      const core::Keypoint& point = people[i].at(id);
      if (point.score > min_keypoint_score && Contains(box, point)) ++inside;
    }
    if (inside == 0) continue;
    const core::Keypoint& nose = people[i].at(core::KeypointId::kNose);
    const float distance = nose.score > min_keypoint_score
                               ? std::hypot(nose.x - centre_x, nose.y - centre_y)
                               : std::numeric_limits<float>::max() * 0.5f;
    if (inside > best_inside || (inside == best_inside && distance < best_distance)) {
      best = static_cast<int>(i);
      best_inside = inside;
      best_distance = distance;
    }
  }
  return best;
}

core::Status CheckBgrImage(const cv::Mat& bgr, std::string_view what) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError(std::string(what) +
                                      " needs a non-empty 8-bit BGR image (3 channels)");
  }
  return absl::OkStatus();
}

}  // namespace pmf::face
