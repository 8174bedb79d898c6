#include "pmf/social/head_pose.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace pmf::social {
namespace {

// The canonical face [mm], in the camera's axes for a face looking straight
// into it (x to the image's right = the person's left, y down, z away from
// the camera), origin at the nose tip (pronasale). Widths and heights are
// adult anthropometric averages (Farkas' head and face norms): outer eye
// corners 90 mm apart (ex-ex) and 38 mm above the nose tip, mouth corners
// 52 mm apart (ch-ch) and 25 mm below it, the chin (menton) 65 mm below it.
// Depths behind the nose tip (eye corners 38 mm, mouth corners 32 mm, chin
// 35 mm) agree within ~5 mm with the face mesh's own relative depth on
// scikit-image's astronaut (frontal) scaled to the same eye-corner width.
const std::array<cv::Point3d, kFaceLandmarks> kCanonicalFace = {{
    {0.0, 0.0, 0.0},       // nose tip
    {0.0, 65.0, 35.0},     // chin
    {-45.0, -38.0, 38.0},  // right eye, outer corner (the person's right: image left)
    {45.0, -38.0, 38.0},   // left eye, outer corner
    {-26.0, 25.0, 32.0},   // right mouth corner
    {26.0, 25.0, 32.0},    // left mouth corner
}};

constexpr double kDegPerRad = 180.0 / CV_PI;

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

}  // namespace

const std::array<cv::Point3d, kFaceLandmarks>& CanonicalFace() { return kCanonicalFace; }

std::optional<HeadAngles> SolveHeadAngles(const FaceLandmarks& landmarks, const Pinhole& camera) {
  if (!(camera.focal_px > 0.0)) return std::nullopt;
  std::vector<cv::Point3d> model(kCanonicalFace.begin(), kCanonicalFace.end());
  std::vector<cv::Point2d> image;
  for (const cv::Point2f& point : landmarks) {
    if (!std::isfinite(point.x) || !std::isfinite(point.y)) return std::nullopt;
    image.emplace_back(point.x, point.y);
  }
  const cv::Matx33d intrinsics(camera.focal_px, 0.0, camera.centre_x_px, 0.0, camera.focal_px,
                               camera.centre_y_px, 0.0, 0.0, 1.0);
  // Start from a face looking straight into the camera at the depth its eye
  // corners' spread gives, through the nose tip: Levenberg-Marquardt from there
  // stays in front of the camera, where a start from scratch (DLT on 6 points)
  // sometimes lands behind it.
  const cv::Point2f& nose = landmarks[static_cast<int>(FaceLandmark::kNoseTip)];
  const double eye_span_px = cv::norm(landmarks[static_cast<int>(FaceLandmark::kLeftEyeOuter)] -
                                      landmarks[static_cast<int>(FaceLandmark::kRightEyeOuter)]);
  const double eye_span_mm = kCanonicalFace[static_cast<int>(FaceLandmark::kLeftEyeOuter)].x -
                             kCanonicalFace[static_cast<int>(FaceLandmark::kRightEyeOuter)].x;
  if (!(eye_span_px > 1.0)) return std::nullopt;
  const double depth = camera.focal_px * eye_span_mm / eye_span_px;
  cv::Vec3d rotation_vector(0.0, 0.0, 0.0);
  cv::Vec3d translation((nose.x - camera.centre_x_px) * depth / camera.focal_px,
                        (nose.y - camera.centre_y_px) * depth / camera.focal_px, depth);
  try {
    if (!cv::solvePnP(model, image, intrinsics, cv::noArray(), rotation_vector, translation,
                      /*useExtrinsicGuess=*/true, cv::SOLVEPNP_ITERATIVE)) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!(translation[2] > 0.0) || !std::isfinite(cv::norm(translation))) return std::nullopt;
  cv::Matx33d head;
  cv::Rodrigues(rotation_vector, head);
  // The head's axes seen along the line of sight.
  const cv::Matx33d relative = LineOfSight(cv::normalize(translation)).t() * head;
  // Forward: out of the face, toward a camera it faces (-z of the canonical
  // face); up: from the chin to the eyes (-y).
  const cv::Vec3d forward = relative * cv::Vec3d(0.0, 0.0, -1.0);
  const cv::Vec3d up = relative * cv::Vec3d(0.0, -1.0, 0.0);
  HeadAngles angles;
  angles.yaw_deg = std::atan2(forward[0], -forward[2]) * kDegPerRad;
  angles.pitch_deg = std::atan2(-forward[1], std::hypot(forward[0], forward[2])) * kDegPerRad;
  // Roll: the head's up against the up it would have untilted (the image's up
  // made perpendicular to the forward direction), signed about forward.
  const cv::Vec3d image_up(0.0, -1.0, 0.0);
  const cv::Vec3d untilted = image_up - forward * image_up.dot(forward);
  if (cv::norm(untilted) > 1e-9) {
    const cv::Vec3d level = cv::normalize(untilted);
    angles.roll_deg = std::atan2(-level.cross(up).dot(forward), level.dot(up)) * kDegPerRad;
  }
  angles.off_camera_deg = std::acos(std::clamp(-forward[2], -1.0, 1.0)) * kDegPerRad;
  return angles;
}

}  // namespace pmf::social
