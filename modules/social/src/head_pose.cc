#include "pmf/social/head_pose.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "pmf/geometry/camera.h"

namespace pmf::social {
namespace {

// [mm] 468 points {x, y, z}, MediaPipe's mesh numbering; written by
// scripts/fit_canonical_mesh_face.py (head_pose.h says from what).
const MeshPoints kCanonicalMeshFace = {{
#include "canonical_mesh_face.inc"
    // clang-format on
}};

constexpr int kNoseTip = static_cast<int>(face::MeshLandmark::kNoseTip);

// The rotation that turns the optical axis (0, 0, 1) onto `direction`
// (unit), about their common normal: the camera frame "looking at" the head.
cv::Matx33d LineOfSight(const cv::Vec3d& direction) {
  const cv::Vec3d axis(0.0, 0.0, 1.0);
  const cv::Vec3d normal = axis.cross(direction);
  const double sine = cv::norm(normal);
  const double cosine = axis.dot(direction);
  if (sine < 1e-9) return cv::Matx33d::eye();
  cv::Vec3d rotation_vector = normal * (std::atan2(sine, cosine) / sine);
  cv::Matx33d rotation;
  cv::Rodrigues(rotation_vector, rotation);
  return rotation;
}

cv::Vec3d Centroid(const MeshPoints& points) {
  cv::Vec3d sum(0.0, 0.0, 0.0);
  for (const cv::Point3f& p : points) sum += cv::Vec3d(p.x, p.y, p.z);
  return sum / static_cast<double>(points.size());
}

// The rotation R that best turns `model` onto `seen` (seen ~ s R model + t,
// least squares over all points: Kabsch's SVD of the cross-covariance, the
// reflection excluded). nullopt when the points span no plane.
std::optional<cv::Matx33d> BestRotation(const MeshPoints& model, const MeshPoints& seen) {
  const cv::Vec3d model_centre = Centroid(model), seen_centre = Centroid(seen);
  cv::Matx33d covariance = cv::Matx33d::zeros();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const cv::Vec3d a = cv::Vec3d(model[i].x, model[i].y, model[i].z) - model_centre;
    const cv::Vec3d b = cv::Vec3d(seen[i].x, seen[i].y, seen[i].z) - seen_centre;
    covariance += a * b.t();
  }
  cv::Matx31d values;
  cv::Matx33d u, vt;
  cv::SVD::compute(covariance, values, u, vt);
  // Two directions at least, or the turn about the third is not defined.
  if (!(values(0) > 0.0) || !(values(1) > 1e-9 * values(0))) return std::nullopt;
  const cv::Matx33d v = vt.t();
  const double handedness = cv::determinant(v * u.t()) < 0.0 ? -1.0 : 1.0;
  return v * cv::Matx33d::diag(cv::Vec3d(1.0, 1.0, handedness)) * u.t();
}

// The angles of a head whose canonical axes are turned by `head` in the
// line-of-sight frame.
HeadAngles AnglesOf(const cv::Matx33d& head) {
  // Forward: out of the face, toward a camera it faces (-z of the canonical
  // face); up: from the chin to the eyes (-y).
  const cv::Vec3d forward = head * cv::Vec3d(0.0, 0.0, -1.0);
  const cv::Vec3d up = head * cv::Vec3d(0.0, -1.0, 0.0);
  HeadAngles angles;
  angles.yaw_deg = geometry::RadToDeg(std::atan2(forward[0], -forward[2]));
  angles.pitch_deg =
      geometry::RadToDeg(std::atan2(-forward[1], std::hypot(forward[0], forward[2])));
  // Roll: the head's up against the up it would have untilted (the image's up
  // made perpendicular to the forward direction), signed about forward.
  const cv::Vec3d image_up(0.0, -1.0, 0.0);
  const cv::Vec3d untilted = image_up - forward * image_up.dot(forward);
  if (cv::norm(untilted) > 1e-9) {
    const cv::Vec3d level = cv::normalize(untilted);
    angles.roll_deg = geometry::RadToDeg(std::atan2(-level.cross(up).dot(forward), level.dot(up)));
  }
  angles.off_camera_deg = geometry::RadToDeg(std::acos(std::clamp(-forward[2], -1.0, 1.0)));
  return angles;
}

}  // namespace

const MeshPoints& CanonicalMeshFace() { return kCanonicalMeshFace; }

MeshPoints AlongLineOfSight(const MeshPoints& points, const Pinhole& camera) {
  const double f = camera.focal_px;
  const cv::Point3f& nose = points[kNoseTip];
  const cv::Vec3d nose_ray((nose.x - camera.centre_x_px) / f, (nose.y - camera.centre_y_px) / f,
                           1.0);
  const cv::Matx33d into_sight = LineOfSight(cv::normalize(nose_ray)).t();
  MeshPoints seen;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Vec3d ray((points[i].x - camera.centre_x_px) / f,
                        (points[i].y - camera.centre_y_px) / f, 1.0);
    const cv::Vec3d turned = into_sight * ray;
    seen[i] = cv::Point3f(static_cast<float>(f * turned[0] / turned[2]),
                          static_cast<float>(f * turned[1] / turned[2]), points[i].z);
  }
  return seen;
}

std::optional<HeadAngles> SolveHeadAngles(const MeshPoints& points, const Pinhole& camera) {
  if (!(camera.focal_px > 0.0) || !std::isfinite(camera.focal_px) ||
      !std::isfinite(camera.centre_x_px) || !std::isfinite(camera.centre_y_px)) {
    return std::nullopt;
  }
  for (const cv::Point3f& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return std::nullopt;
  }
  const std::optional<cv::Matx33d> head =
      BestRotation(kCanonicalMeshFace, AlongLineOfSight(points, camera));
  if (!head) return std::nullopt;
  return AnglesOf(*head);
}

}  // namespace pmf::social
