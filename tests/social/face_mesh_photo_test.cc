// The converted face mesh on a real face (scikit-image's astronaut, Debian
// python3-skimage): a face flag near 1, the landmarks where a person sees
// them on the photo (nose tip, eye corners, chin: checked on a 2x crop
// with the points drawn), a head pointing at the camera; a crop of plain
// background is not a face. Also the keypoint fallback when there is no mesh.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/face/face_mesh.h"
#include "pmf/social/head_orientation.h"

namespace pmf::social {
namespace {

// [px] astronaut.png (512x512): where a person puts the tip of the nose and
// the bottom of the chin (below MoveNet's nose keypoint, 222, 122).
constexpr float kNoseX = 222, kNoseY = 130;
constexpr float kChinY = 172;  // the bottom of the chin
constexpr float kTolerance = 8;

TEST(FaceMeshPhotoTest, FindsTheAstronautsFaceAndItPointsAtTheCamera) {
  const cv::Mat image = cv::imread((core::DataDir() / "skimage/astronaut.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";
  auto mesh = face::FaceMesh::Create();
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  const face::FaceCrop crop{.centre = {215, 110}, .side = 150, .angle_rad = 0};
  auto result = (*mesh)->Run(image, crop);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_GT(result->face_flag, 0.9f);
  const cv::Point3f& nose = result->at(face::MeshLandmark::kNoseTip);
  EXPECT_NEAR(nose.x, kNoseX, kTolerance);
  EXPECT_NEAR(nose.y, kNoseY, kTolerance);
  EXPECT_NEAR(result->at(face::MeshLandmark::kChin).y, kChinY, kTolerance);
  // The person's right eye is at image left.
  EXPECT_LT(result->at(face::MeshLandmark::kRightEyeOuter).x, nose.x - 20);
  EXPECT_GT(result->at(face::MeshLandmark::kLeftEyeOuter).x, nose.x + 20);
  // A crop turned by 30 degrees finds the same nose (the mapping back is right).
  const face::FaceCrop turned{.centre = {215, 110}, .side = 150, .angle_rad = 0.5236f};
  auto again = (*mesh)->Run(image, turned);
  ASSERT_TRUE(again.ok());
  EXPECT_NEAR(again->at(face::MeshLandmark::kNoseTip).x, nose.x, 4);
  EXPECT_NEAR(again->at(face::MeshLandmark::kNoseTip).y, nose.y, 4);

  const Pinhole camera{512 / 2 / std::tan(28.6 * CV_PI / 180.0), 256, 256};
  const std::optional<HeadAngles> angles = SolveHeadAngles(result->points, camera);
  ASSERT_TRUE(angles.has_value());
  EXPECT_LT(angles->off_camera_deg, 15.0) << "she looks into the camera";
  // The second pass's crop from these landmarks holds her whole face: about
  // the face's size enlarged 1.5x, centred within a few pixels of her nose.
  const std::optional<face::FaceCrop> second = MeshCropFromLandmarks(*result);
  ASSERT_TRUE(second.has_value());
  EXPECT_NEAR(second->centre.x, kNoseX, 12);
  EXPECT_NEAR(second->centre.y, kNoseY, 20);
  EXPECT_GT(second->side, 1.5f * (kChinY - kNoseY) * 2);
  EXPECT_LT(second->side, 250.0f);
  auto again_second = (*mesh)->Run(image, *second);
  ASSERT_TRUE(again_second.ok());
  EXPECT_GT(again_second->face_flag, 0.9f);
  EXPECT_NEAR(again_second->at(face::MeshLandmark::kNoseTip).x, nose.x, 4);

  // Plain wall above her head: no face.
  auto wall = (*mesh)->Run(image, {.centre = {420, 40}, .side = 60, .angle_rad = 0});
  ASSERT_TRUE(wall.ok());
  EXPECT_LT(wall->face_flag, 0.5f);
  // A bad crop is refused, not run.
  EXPECT_EQ((*mesh)->Run(image, {.centre = {0, 0}, .side = 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(face::FaceMesh::Create("/nonexistent/facemesh.onnx").ok());
}

TEST(FaceMeshPhotoTest, WithoutAMeshTheKeypointCuesAnswer) {
  const HeadOrientation keypoints_only(nullptr);
  core::Person person;
  person.at(core::KeypointId::kNose) = {320, 215, 0.9f};
  person.at(core::KeypointId::kRightEye) = {300, 200, 0.9f};
  person.at(core::KeypointId::kLeftEye) = {340, 200, 0.9f};
  const cv::Mat frame(480, 640, CV_8UC3, cv::Scalar::all(128));
  auto attention = keypoints_only.Estimate(frame, person, {500, 320, 240}, AttentionConfig{});
  ASSERT_TRUE(attention.ok());
  ASSERT_TRUE(attention->has_value());
  EXPECT_EQ((*attention)->source, AttentionSource::kKeypoints);
  EXPECT_TRUE((*attention)->attending);
  EXPECT_FALSE((*attention)->head.has_value());
}

}  // namespace
}  // namespace pmf::social
