#include "pmf/social/head_orientation.h"

#include <algorithm>
#include <cmath>

namespace pmf::social {
namespace {

using core::KeypointId;

// MoveNet's ears are ~2.25 eye distances apart on a frontal face
// (face/keypoint_face_detector.cc measured it on face-api's samples).
constexpr double kEarsPerEyeDistance = 2.25;
// [eye distances] the face's middle (between the eyes and the mouth) below the
// mid-eye point, along the face's own down direction.
constexpr double kCentreBelowEyes = 0.5;

double Distance(const core::Keypoint& a, const core::Keypoint& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

std::optional<face::FaceCrop> MeshCropFromHead(const core::Person& person,
                                               const AttentionConfig& config) {
  const auto seen = [&](KeypointId id) { return person.at(id).score > config.min_keypoint_score; };
  if (!seen(KeypointId::kLeftEye) || !seen(KeypointId::kRightEye)) return std::nullopt;
  const core::Keypoint& left_eye = person.at(KeypointId::kLeftEye);
  const core::Keypoint& right_eye = person.at(KeypointId::kRightEye);
  double size = Distance(left_eye, right_eye);
  if (seen(KeypointId::kLeftEar) && seen(KeypointId::kRightEar)) {
    size =
        std::max(size, Distance(person.at(KeypointId::kLeftEar), person.at(KeypointId::kRightEar)) /
                           kEarsPerEyeDistance);
  }
  if (!(size > 0.0)) return std::nullopt;
  // The eye line from the person's right eye to the left: level for a
  // person facing the camera upright.
  const double angle = std::atan2(left_eye.y - right_eye.y, left_eye.x - right_eye.x);
  // The face's down direction: the eye line turned +90 degrees (y down).
  const double down_x = -std::sin(angle), down_y = std::cos(angle);
  face::FaceCrop crop;
  crop.centre = {
      static_cast<float>((left_eye.x + right_eye.x) * 0.5 + kCentreBelowEyes * size * down_x),
      static_cast<float>((left_eye.y + right_eye.y) * 0.5 + kCentreBelowEyes * size * down_y)};
  crop.side = static_cast<float>(config.mesh_crop_eye_distances * size);
  crop.angle_rad = static_cast<float>(angle);
  return crop;
}

FaceLandmarks LandmarksFromMesh(const face::FaceMeshResult& mesh) {
  using face::MeshLandmark;
  const auto at = [&](MeshLandmark id) {
    const cv::Point3f& p = mesh.at(id);
    return cv::Point2f(p.x, p.y);
  };
  FaceLandmarks landmarks;
  landmarks[static_cast<int>(FaceLandmark::kNoseTip)] = at(MeshLandmark::kNoseTip);
  landmarks[static_cast<int>(FaceLandmark::kChin)] = at(MeshLandmark::kChin);
  landmarks[static_cast<int>(FaceLandmark::kRightEyeOuter)] = at(MeshLandmark::kRightEyeOuter);
  landmarks[static_cast<int>(FaceLandmark::kLeftEyeOuter)] = at(MeshLandmark::kLeftEyeOuter);
  landmarks[static_cast<int>(FaceLandmark::kMouthRight)] = at(MeshLandmark::kMouthRight);
  landmarks[static_cast<int>(FaceLandmark::kMouthLeft)] = at(MeshLandmark::kMouthLeft);
  return landmarks;
}

core::StatusOr<std::optional<Attention>> HeadOrientation::Estimate(
    const cv::Mat& bgr, const core::Person& person, const Pinhole& camera,
    const AttentionConfig& config) const {
  std::optional<Attention> keypoints = EstimateAttention(person, config);
  if (!keypoints || mesh_ == nullptr) return keypoints;
  const std::optional<face::FaceCrop> crop = MeshCropFromHead(person, config);
  const double eye_distance =
      Distance(person.at(KeypointId::kLeftEye), person.at(KeypointId::kRightEye));
  if (!crop || eye_distance < config.mesh_min_eye_distance_px) return keypoints;
  PMF_ASSIGN_OR_RETURN(const face::FaceMeshResult mesh, mesh_->Run(bgr, *crop));
  if (mesh.face_flag < config.mesh_min_face_flag) return keypoints;
  const std::optional<HeadAngles> head = SolveHeadAngles(LandmarksFromMesh(mesh), camera);
  if (!head) return keypoints;
  return std::optional<Attention>(AttentionFromHead(*head, config));
}

}  // namespace pmf::social
