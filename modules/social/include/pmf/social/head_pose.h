// Head orientation from six face landmarks through the frame's pinhole camera
// (cv::solvePnP against a canonical adult face), as angles relative to the
// line of sight: yaw = pitch = 0 is a head pointing straight at the camera,
// wherever in the frame it is.
//
// Frames and signs (docs/social.md):
//   camera: x right, y down, z along the optical axis (OpenCV's).
//   line of sight: the camera frame turned so its z axis runs from the camera
//     through the nose tip; yaw, pitch and roll are measured in it.
//   yaw > 0: the head turns to its own left (its face toward the image's
//     right for a person facing the camera); pitch > 0: chin up; roll > 0:
//     the top of the head tilts toward the image's right (the person's left
//     shoulder). off_camera: the angle between the face's forward direction
//     and the line from the head to the camera, yaw and pitch together.
#pragma once

#include <array>
#include <optional>

#include <opencv2/core.hpp>

namespace pmf::social {

struct HeadAngles {
  double yaw_deg = 0.0;         // [deg]
  double pitch_deg = 0.0;       // [deg]
  double roll_deg = 0.0;        // [deg]
  double off_camera_deg = 0.0;  // [deg] in [0, 180]
};

// The six landmarks, in the image's pixels, in this order.
enum class FaceLandmark {
  kNoseTip,
  kChin,
  kRightEyeOuter,  // the person's right
  kLeftEyeOuter,
  kMouthRight,
  kMouthLeft,
};
inline constexpr int kFaceLandmarks = 6;
using FaceLandmarks = std::array<cv::Point2f, kFaceLandmarks>;

// The pinhole the landmarks were seen through (geometry::CameraModel's).
struct Pinhole {
  double focal_px = 0.0;  // [px]
  double centre_x_px = 0.0;
  double centre_y_px = 0.0;
};

// The canonical adult face the landmarks are solved against [mm], in the
// order of FaceLandmark, in the camera's axes for a face looking straight into
// it, origin at the nose tip (head_pose.cc says where each point comes from).
const std::array<cv::Point3d, kFaceLandmarks>& CanonicalFace();

// nullopt when the solver fails or puts the face behind the camera.
std::optional<HeadAngles> SolveHeadAngles(const FaceLandmarks& landmarks, const Pinhole& camera);

}  // namespace pmf::social
