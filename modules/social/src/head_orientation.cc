#include "pmf/social/head_orientation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pmf::social {
namespace {

using core::KeypointId;

// MoveNet's ears are ~2.25 eye distances apart on a frontal face
// (face/keypoint_face_detector.cc measured it on face-api's samples).
constexpr double kEarsPerEyeDistance = 2.25;
// [eye distances] the face's middle (between the eyes and the mouth) below the
// mid-eye point, along the face's own down direction.
constexpr double kCentreBelowEyes = 0.5;

}  // namespace

std::optional<face::FaceCrop> MeshCropFromHead(const core::Person& person,
                                               const AttentionConfig& config) {
  const auto seen = [&](KeypointId id) { return person.at(id).score > config.min_keypoint_score; };
  if (!seen(KeypointId::kLeftEye) || !seen(KeypointId::kRightEye)) return std::nullopt;
  const core::Keypoint& left_eye = person.at(KeypointId::kLeftEye);
  const core::Keypoint& right_eye = person.at(KeypointId::kRightEye);
  double size = core::KeypointDistance(left_eye, right_eye);
  if (seen(KeypointId::kLeftEar) && seen(KeypointId::kRightEar)) {
    size = std::max(size, core::KeypointDistance(person.at(KeypointId::kLeftEar),
                                                 person.at(KeypointId::kRightEar)) /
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

std::optional<face::FaceCrop> MeshCropFromLandmarks(const face::FaceMeshResult& mesh) {
  using face::MeshLandmark;
  const cv::Point3f& right = mesh.at(MeshLandmark::kRightEyeOuter);
  const cv::Point3f& left = mesh.at(MeshLandmark::kLeftEyeOuter);
  const double angle = std::atan2(left.y - right.y, left.x - right.x);
  if (!std::isfinite(angle)) return std::nullopt;
  // The landmarks' box in the frame turned by -angle (eye corners level).
  const double c = std::cos(angle), s = std::sin(angle);
  double min_u = HUGE_VAL, max_u = -HUGE_VAL, min_v = HUGE_VAL, max_v = -HUGE_VAL;
  for (const cv::Point3f& p : mesh.points) {
    const double u = c * p.x + s * p.y, v = -s * p.x + c * p.y;
    min_u = std::min(min_u, u), max_u = std::max(max_u, u);
    min_v = std::min(min_v, v), max_v = std::max(max_v, v);
  }
  const double side = kMeshRecropScale * std::max(max_u - min_u, max_v - min_v);
  if (!(side > 1.0) || !std::isfinite(side)) return std::nullopt;
  const double mid_u = 0.5 * (min_u + max_u), mid_v = 0.5 * (min_v + max_v);
  face::FaceCrop crop;
  crop.centre = {static_cast<float>(c * mid_u - s * mid_v),
                 static_cast<float>(s * mid_u + c * mid_v)};
  crop.side = static_cast<float>(side);
  crop.angle_rad = static_cast<float>(angle);
  return crop;
}

double MeshCropMove(const face::FaceCrop& first, const face::FaceCrop& second) {
  const double shift =
      std::hypot(second.centre.x - first.centre.x, second.centre.y - first.centre.y);
  const double turn = std::abs(std::remainder(
      static_cast<double>(second.angle_rad) - first.angle_rad, 2.0 * std::numbers::pi));
  return shift / first.side + 0.5 * turn;
}

std::optional<face::FaceCrop> HeadOrientation::FirstCrop(const core::Person& person,
                                                         const AttentionConfig& config) {
  std::optional<face::FaceCrop> crop = MeshCropFromHead(person, config);
  if (!crop) return std::nullopt;
  const double eye_distance =
      core::KeypointDistance(person.at(KeypointId::kLeftEye), person.at(KeypointId::kRightEye));
  if (eye_distance < config.mesh_min_eye_distance_px) return std::nullopt;
  return crop;
}

core::StatusOr<face::FaceMeshResult> HeadOrientation::RunMesh(const cv::Mat& bgr,
                                                              const face::FaceCrop& crop) const {
  mesh_runs_.fetch_add(1, std::memory_order_relaxed);
  return mesh_->Run(bgr, crop);
}

core::StatusOr<std::optional<face::FaceMeshResult>> HeadOrientation::Mesh(
    const cv::Mat& bgr, const core::Person& person, const AttentionConfig& config) const {
  using Answer = std::optional<face::FaceMeshResult>;
  if (mesh_ == nullptr) return Answer();
  const std::optional<face::FaceCrop> crop = FirstCrop(person, config);
  if (!crop) return Answer();
  PMF_ASSIGN_OR_RETURN(face::FaceMeshResult mesh, RunMesh(bgr, *crop));
  if (mesh.face_flag < config.mesh_min_face_flag) return Answer();
  if (config.mesh_passes < 2) return Answer(std::move(mesh));
  const std::optional<face::FaceCrop> recrop = MeshCropFromLandmarks(mesh);
  // A crop where the first one was would see the same pixels again.
  if (!recrop || MeshCropMove(*crop, *recrop) <= config.mesh_recrop_min_move)
    return Answer(std::move(mesh));
  PMF_ASSIGN_OR_RETURN(face::FaceMeshResult second, RunMesh(bgr, *recrop));
  // A second look less sure of a face than `mesh_min_face_flag` (a small,
  // blurred face whose first crop held more context) keeps the first pass's
  // landmarks, which passed it.
  if (second.face_flag < config.mesh_min_face_flag) return Answer(std::move(mesh));
  return Answer(std::move(second));
}

core::StatusOr<std::optional<face::FaceMeshResult>> HeadOrientation::MeshOnStream(
    const cv::Mat& bgr, const core::Person& person, const AttentionConfig& config,
    const std::optional<face::FaceCrop>& carried) const {
  if (mesh_ == nullptr) return std::optional<face::FaceMeshResult>();
  const std::optional<face::FaceCrop> crop = FirstCrop(person, config);
  if (carried && crop && MeshCropMove(*crop, *carried) <= kMaxCarriedCropMove) {
    PMF_ASSIGN_OR_RETURN(face::FaceMeshResult tracked, RunMesh(bgr, *carried));
    if (tracked.face_flag >= config.mesh_min_face_flag) {
      return std::optional<face::FaceMeshResult>(std::move(tracked));
    }
  }
  return Mesh(bgr, person, config);
}

core::StatusOr<std::optional<Attention>> HeadOrientation::Estimate(
    const cv::Mat& bgr, const core::Person& person, const Pinhole& camera,
    const AttentionConfig& config) const {
  PMF_ASSIGN_OR_RETURN(StreamLook look,
                       EstimateOnStream(bgr, person, camera, config, std::nullopt));
  return std::move(look.attention);
}

core::StatusOr<StreamLook> HeadOrientation::EstimateOnStream(
    const cv::Mat& bgr, const core::Person& person, const Pinhole& camera,
    const AttentionConfig& config, const std::optional<face::FaceCrop>& carried) const {
  StreamLook look;
  look.attention = EstimateAttention(person, config);
  if (!look.attention) return look;
  PMF_ASSIGN_OR_RETURN(const std::optional<face::FaceMeshResult> mesh,
                       MeshOnStream(bgr, person, config, carried));
  if (!mesh) return look;
  look.next_crop = MeshCropFromLandmarks(*mesh);
  const std::optional<HeadAngles> head = SolveHeadAngles(mesh->points, camera);
  if (head) look.attention = AttentionFromHead(*head, config);
  return look;
}

}  // namespace pmf::social
