// The head pose solver on the canonical face projected through a pinhole at
// known angles and places in the frame, the attention it gives, and the mesh
// crop cut from head keypoints.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "pmf/social/attention.h"
#include "pmf/social/head_orientation.h"
#include "pmf/social/head_pose.h"

namespace pmf::social {
namespace {

// Pepper's head camera at 640x480 (57.2 degrees): f = 320 / tan(28.6 deg).
const Pinhole kCamera{320.0 / std::tan(28.6 * CV_PI / 180.0), 320.0, 240.0};

double Rad(double deg) { return deg * CV_PI / 180.0; }

// The canonical face turned by roll, pitch (> 0 chin up) and yaw (about the
// vertical axis, > 0 toward the image's right), relative to the line of sight, its nose tip at
// `nose_mm` in the camera frame, projected.
FaceLandmarks Project(double yaw_deg, double pitch_deg, double roll_deg, cv::Vec3d nose_mm) {
  // The head's own turn, seen along the optical axis.
  const cv::Matx33d yaw(std::cos(Rad(yaw_deg)), 0, -std::sin(Rad(yaw_deg)), 0, 1, 0,
                        std::sin(Rad(yaw_deg)), 0, std::cos(Rad(yaw_deg)));
  // Chin up: the forward direction (-z) tips toward -y (up in the image).
  const cv::Matx33d pitch(1, 0, 0, 0, std::cos(Rad(pitch_deg)), std::sin(Rad(pitch_deg)), 0,
                          -std::sin(Rad(pitch_deg)), std::cos(Rad(pitch_deg)));
  const cv::Matx33d roll(std::cos(Rad(roll_deg)), -std::sin(Rad(roll_deg)), 0,
                         std::sin(Rad(roll_deg)), std::cos(Rad(roll_deg)), 0, 0, 0, 1);
  // Then the line of sight: the optical axis turned onto the nose's direction.
  const cv::Vec3d axis(0, 0, 1), direction = cv::normalize(nose_mm);
  const cv::Vec3d normal = axis.cross(direction);
  cv::Matx33d sight = cv::Matx33d::eye();
  if (cv::norm(normal) > 1e-12) {
    cv::Rodrigues(cv::Vec3d(normal * (std::acos(axis.dot(direction)) / cv::norm(normal))), sight);
  }
  // Roll about the face's own axis, pitch, then yaw about the vertical: the
  // forward direction is (cos p sin y, -sin p, -cos p cos y) as head_pose.h
  // reads it.
  const cv::Matx33d head = sight * yaw * pitch * roll;
  FaceLandmarks landmarks;
  for (int i = 0; i < kFaceLandmarks; ++i) {
    const cv::Vec3d p = head * cv::Vec3d(CanonicalFace()[i]) + nose_mm;
    landmarks[i] =
        cv::Point2f(static_cast<float>(kCamera.focal_px * p[0] / p[2] + kCamera.centre_x_px),
                    static_cast<float>(kCamera.focal_px * p[1] / p[2] + kCamera.centre_y_px));
  }
  return landmarks;
}

TEST(HeadPoseTest, RecoversTurnsRelativeToTheLineOfSight) {
  struct Case {
    double yaw, pitch, roll;
    cv::Vec3d nose_mm;
  };
  const Case cases[] = {
      {0, 0, 0, {0, 0, 2000}},           // straight at the camera, centred
      {30, 0, 0, {0, 0, 2000}},          // turned to its own left
      {-25, 10, 0, {0, 0, 1500}},        // to its right, chin up
      {0, -30, 0, {0, 200, 3000}},       // bowed, below the axis
      {15, -10, 0, {-600, -100, 2500}},  // turned and bowed, left of the frame
      {0, 0, 20, {300, -100, 2500}},     // tilted toward its left shoulder
      {0, 0, 0, {900, 0, 2000}},         // off-axis, pointing at the camera
  };
  for (const Case& c : cases) {
    const std::optional<HeadAngles> angles =
        SolveHeadAngles(Project(c.yaw, c.pitch, c.roll, c.nose_mm), kCamera);
    ASSERT_TRUE(angles.has_value());
    EXPECT_NEAR(angles->yaw_deg, c.yaw, 0.5) << c.yaw << " " << c.pitch << " " << c.roll;
    EXPECT_NEAR(angles->pitch_deg, c.pitch, 0.5) << c.yaw << " " << c.pitch << " " << c.roll;
    EXPECT_NEAR(angles->roll_deg, c.roll, 0.5) << c.yaw << " " << c.pitch << " " << c.roll;
    // yaw then pitch: the forward direction's angle from the line of sight.
    const double off = std::acos(std::cos(Rad(c.yaw)) * std::cos(Rad(c.pitch))) * 180.0 / CV_PI;
    EXPECT_NEAR(angles->off_camera_deg, off, 0.5);
  }
}

TEST(HeadPoseTest, AnOffAxisHeadFacingTheCameraAxisIsNotLookingAtIt) {
  // 1 m to the side at 2 m, the face parallel to the image plane (pointing
  // along the optical axis, not at the camera): 26.6 degrees off the camera.
  const double side_deg = std::atan2(1000.0, 2000.0) * 180.0 / CV_PI;
  const std::optional<HeadAngles> angles =
      SolveHeadAngles(Project(side_deg, 0, 0, {1000, 0, 2000}), kCamera);
  ASSERT_TRUE(angles.has_value());
  EXPECT_NEAR(angles->off_camera_deg, side_deg, 0.5);
  const AttentionConfig config;  // tolerance 22 degrees
  EXPECT_FALSE(AttentionFromHead(*angles, config).attending);
}

TEST(HeadPoseTest, AttentionFromHeadIsTheToleranceAndAScoreThatFallsWithTheAngle) {
  AttentionConfig config;
  config.tolerance_deg = 20.0;
  const Attention at = AttentionFromHead({.off_camera_deg = 0.0}, config);
  EXPECT_TRUE(at.attending);
  EXPECT_DOUBLE_EQ(at.score, 1.0);
  EXPECT_EQ(at.source, AttentionSource::kFaceMesh);
  ASSERT_TRUE(at.head.has_value());
  EXPECT_DOUBLE_EQ(at.tolerance_deg, 20.0);
  EXPECT_TRUE(AttentionFromHead({.off_camera_deg = 20.0}, config).attending);
  EXPECT_DOUBLE_EQ(AttentionFromHead({.off_camera_deg = 20.0}, config).score, 0.5);
  EXPECT_FALSE(AttentionFromHead({.off_camera_deg = 20.5}, config).attending);
  EXPECT_DOUBLE_EQ(AttentionFromHead({.off_camera_deg = 60.0}, config).score, 0.0);
}

TEST(HeadPoseTest, DegenerateLandmarksGiveNoAngles) {
  FaceLandmarks same;
  same.fill(cv::Point2f(100, 100));
  EXPECT_FALSE(SolveHeadAngles(same, kCamera).has_value());
  FaceLandmarks bad = Project(0, 0, 0, {0, 0, 2000});
  bad[0].x = std::nanf("");
  EXPECT_FALSE(SolveHeadAngles(bad, kCamera).has_value());
  EXPECT_FALSE(SolveHeadAngles(Project(0, 0, 0, {0, 0, 2000}), Pinhole{}).has_value());
}

TEST(HeadPoseTest, MeshCropIsCentredBelowTheEyesAndTurnedWithThem) {
  core::Person person;
  const AttentionConfig config;  // 3.5 eye distances
  // The person's right eye at image left; eyes 40 px apart, level.
  person.at(core::KeypointId::kRightEye) = {300, 200, 0.9f};
  person.at(core::KeypointId::kLeftEye) = {340, 200, 0.9f};
  std::optional<face::FaceCrop> crop = MeshCropFromHead(person, config);
  ASSERT_TRUE(crop.has_value());
  EXPECT_NEAR(crop->centre.x, 320, 1e-3);
  EXPECT_NEAR(crop->centre.y, 220, 1e-3);  // half an eye distance below
  EXPECT_NEAR(crop->side, 140, 1e-3);
  EXPECT_NEAR(crop->angle_rad, 0.0, 1e-6);
  // Tilted 90 degrees (lying on the right side: the left eye below the right).
  person.at(core::KeypointId::kLeftEye) = {300, 240, 0.9f};
  crop = MeshCropFromHead(person, config);
  ASSERT_TRUE(crop.has_value());
  EXPECT_NEAR(crop->angle_rad, CV_PI / 2, 1e-6);
  EXPECT_NEAR(crop->centre.x, 280, 1e-3);  // "below" the eyes is image left now
  // Turned: the ears give the head's size when the eyes are foreshortened.
  person.at(core::KeypointId::kLeftEye) = {310, 200, 0.9f};
  person.at(core::KeypointId::kRightEar) = {270, 205, 0.9f};
  person.at(core::KeypointId::kLeftEar) = {360, 205, 0.9f};
  crop = MeshCropFromHead(person, config);
  ASSERT_TRUE(crop.has_value());
  EXPECT_NEAR(crop->side, 3.5 * 90 / 2.25, 1e-3);
  // One eye hidden: no crop.
  person.at(core::KeypointId::kLeftEye).score = 0.0f;
  EXPECT_FALSE(MeshCropFromHead(person, config).has_value());
}

TEST(HeadPoseTest, ConfigRejectsOutOfRangeKnobs) {
  EXPECT_TRUE(AttentionConfig{}.Validate().ok());
  AttentionConfig config;
  config.tolerance_deg = 0.0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.mesh_min_eye_distance_px = -1.0;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.mesh_crop_eye_distances = 0.5;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.mesh_min_face_flag = 1.0;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::social
