// The head pose solver on the canonical mesh face turned by known angles,
// placed in the frame and seen through a pinhole as the face mesh reports a
// face (x, y projected, z the depth in the same pixels), the attention it
// gives, and the two mesh crops: from head keypoints and from a first
// pass's landmarks.
#include <cmath>
#include <numbers>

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
// vertical axis, > 0 toward the image's right), relative to the line of
// sight, its nose tip at `nose_mm` in the camera frame, seen as the mesh
// reports it: x, y through the pinhole; z the depth behind the nose tip along
// the line of sight (the network reads depth from the face's appearance,
// which is the face as seen from the camera's direction), in the pixels of a
// millimetre at the nose's distance.
MeshPoints Project(double yaw_deg, double pitch_deg, double roll_deg, cv::Vec3d nose_mm) {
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
  const double distance_mm = cv::norm(nose_mm);
  const double px_per_mm = kCamera.focal_px / distance_mm;
  MeshPoints points;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point3f& c = CanonicalMeshFace()[i];
    const cv::Vec3d p = head * cv::Vec3d(c.x, c.y, c.z) + nose_mm;
    points[i] =
        cv::Point3f(static_cast<float>(kCamera.focal_px * p[0] / p[2] + kCamera.centre_x_px),
                    static_cast<float>(kCamera.focal_px * p[1] / p[2] + kCamera.centre_y_px),
                    static_cast<float>(((sight.t() * p)[2] - distance_mm) * px_per_mm));
  }
  return points;
}

// [deg] how close the angles come back: the projection's own perspective
// (the face's depth, ~10 cm, against 1.5-3 m) is all the solver does not
// model; measured at most 0.4 on these cases.
constexpr double kAngleTolerance = 1.0;

TEST(HeadPoseTest, CanonicalFaceIsMirrorSymmetricWithTheNoseAtTheOrigin) {
  const MeshPoints& face = CanonicalMeshFace();
  using face::MeshLandmark;
  const auto at = [&](MeshLandmark id) { return face[static_cast<int>(id)]; };
  EXPECT_EQ(at(MeshLandmark::kNoseTip), cv::Point3f(0, 0, 0));
  // The outer eye corners 90 mm apart, mirror images; the chin on the midline
  // below the nose; everything behind the nose tip.
  EXPECT_NEAR(at(MeshLandmark::kLeftEyeOuter).x - at(MeshLandmark::kRightEyeOuter).x, 90.0f, 0.02f);
  EXPECT_NEAR(at(MeshLandmark::kLeftEyeOuter).x, -at(MeshLandmark::kRightEyeOuter).x, 0.02f);
  EXPECT_NEAR(at(MeshLandmark::kLeftEyeOuter).z, at(MeshLandmark::kRightEyeOuter).z, 0.02f);
  EXPECT_NEAR(at(MeshLandmark::kMouthLeft).x, -at(MeshLandmark::kMouthRight).x, 0.02f);
  EXPECT_NEAR(at(MeshLandmark::kChin).x, 0.0f, 0.02f);
  EXPECT_GT(at(MeshLandmark::kChin).y, 50.0f);
  EXPECT_LT(at(MeshLandmark::kLeftEyeOuter).y, -20.0f);
  for (const cv::Point3f& p : face) EXPECT_GT(p.z, -5.0f);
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
      {-10, 5, -15, {-800, 500, 2000}},  // off-axis in both directions, all three
  };
  for (const Case& c : cases) {
    const std::optional<HeadAngles> angles =
        SolveHeadAngles(Project(c.yaw, c.pitch, c.roll, c.nose_mm), kCamera);
    ASSERT_TRUE(angles.has_value());
    EXPECT_NEAR(angles->yaw_deg, c.yaw, kAngleTolerance)
        << c.yaw << " " << c.pitch << " " << c.roll;
    EXPECT_NEAR(angles->pitch_deg, c.pitch, kAngleTolerance)
        << c.yaw << " " << c.pitch << " " << c.roll;
    EXPECT_NEAR(angles->roll_deg, c.roll, kAngleTolerance)
        << c.yaw << " " << c.pitch << " " << c.roll;
    // yaw then pitch: the forward direction's angle from the line of sight.
    const double off = std::acos(std::cos(Rad(c.yaw)) * std::cos(Rad(c.pitch))) * 180.0 / CV_PI;
    EXPECT_NEAR(angles->off_camera_deg, off, kAngleTolerance);
  }
}

TEST(HeadPoseTest, AnOffAxisHeadFacingTheCameraAxisIsNotLookingAtIt) {
  // 1 m to the side at 2 m, the face parallel to the image plane (pointing
  // along the optical axis, not at the camera): 26.6 degrees off the camera.
  const double side_deg = std::atan2(1000.0, 2000.0) * 180.0 / CV_PI;
  const std::optional<HeadAngles> angles =
      SolveHeadAngles(Project(side_deg, 0, 0, {1000, 0, 2000}), kCamera);
  ASSERT_TRUE(angles.has_value());
  EXPECT_NEAR(angles->off_camera_deg, side_deg, kAngleTolerance);
  const AttentionConfig config;  // tolerance 20 degrees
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

TEST(HeadPoseTest, DegenerateMeshesGiveNoAngles) {
  MeshPoints same;
  same.fill(cv::Point3f(100, 100, 0));
  EXPECT_FALSE(SolveHeadAngles(same, kCamera).has_value());
  MeshPoints line;  // all on one line: no turn about it is defined
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = cv::Point3f(100.0f + i, 100, 0);
  EXPECT_FALSE(SolveHeadAngles(line, kCamera).has_value());
  MeshPoints bad = Project(0, 0, 0, {0, 0, 2000});
  bad[0].z = std::nanf("");
  EXPECT_FALSE(SolveHeadAngles(bad, kCamera).has_value());
  EXPECT_FALSE(SolveHeadAngles(Project(0, 0, 0, {0, 0, 2000}), Pinhole{}).has_value());
}

TEST(HeadPoseTest, SecondCropIsTheLandmarksBoxEnlargedAndTurnedWithTheEyeCorners) {
  // Landmarks filling a box 80 px wide and 100 px tall, turned by 20 degrees
  // about (300, 200), the outer eye corners level in the box's own frame.
  const double angle = Rad(20);
  const cv::Point2d centre(300, 200);
  const auto place = [&](double u, double v) {
    return cv::Point3f(static_cast<float>(centre.x + std::cos(angle) * u - std::sin(angle) * v),
                       static_cast<float>(centre.y + std::sin(angle) * u + std::cos(angle) * v),
                       0.0f);
  };
  face::FaceMeshResult mesh;
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    const int corner = static_cast<int>(i % 4);
    mesh.points[i] = place(corner % 2 == 0 ? -40 : 40, corner < 2 ? -50 : 50);
  }
  mesh.points[static_cast<int>(face::MeshLandmark::kRightEyeOuter)] = place(-30, -20);
  mesh.points[static_cast<int>(face::MeshLandmark::kLeftEyeOuter)] = place(30, -20);
  const std::optional<face::FaceCrop> crop = MeshCropFromLandmarks(mesh);
  ASSERT_TRUE(crop.has_value());
  EXPECT_NEAR(crop->angle_rad, angle, 1e-5);
  EXPECT_NEAR(crop->centre.x, centre.x, 1e-3);
  EXPECT_NEAR(crop->centre.y, centre.y, 1e-3);
  EXPECT_NEAR(crop->side, kMeshRecropScale * 100, 1e-3);
  // A mesh with no extent gives no crop.
  mesh.points.fill(cv::Point3f(10, 10, 0));
  EXPECT_FALSE(MeshCropFromLandmarks(mesh).has_value());
}

TEST(HeadPoseTest, MeshCropMoveIsTheShiftPlusHalfTheTurnInSides) {
  const face::FaceCrop first{/*centre=*/{100, 100}, /*side=*/50, /*angle_rad=*/0.0f};
  EXPECT_NEAR(MeshCropMove(first, first), 0.0, 1e-9);
  // A 5 px shift on a 50 px side: 0.1 of a side.
  face::FaceCrop second = first;
  second.centre = {103, 104};
  EXPECT_NEAR(MeshCropMove(first, second), 0.1, 1e-6);
  // A turn of 0.2 rad moves the edges' middles by 0.1 of a side, either way
  // and across +-pi.
  second = first;
  second.angle_rad = -0.2f;
  EXPECT_NEAR(MeshCropMove(first, second), 0.1, 1e-6);
  face::FaceCrop upside_down = first;
  upside_down.angle_rad = static_cast<float>(std::numbers::pi - 0.1);
  second = upside_down;
  second.angle_rad = static_cast<float>(-std::numbers::pi + 0.1);
  EXPECT_NEAR(MeshCropMove(upside_down, second), 0.1, 1e-6);
  // A larger crop at the same place and turn has not moved.
  second = first;
  second.side = 60;
  EXPECT_NEAR(MeshCropMove(first, second), 0.0, 1e-9);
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
  config = {};
  config.mesh_passes = 3;
  EXPECT_FALSE(config.Validate().ok());
  config.mesh_passes = 1;
  EXPECT_TRUE(config.Validate().ok());
  config = {};
  config.mesh_recrop_min_move = -0.1;
  EXPECT_FALSE(config.Validate().ok());
  config.mesh_recrop_min_move = std::nan("");
  EXPECT_FALSE(config.Validate().ok());
  config.mesh_recrop_min_move = 0.0;  // always a second pass
  EXPECT_TRUE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::social
