// The converted face mesh on a real face (scikit-image's astronaut, Debian
// python3-skimage): a face flag near 1, the landmarks where a person sees
// them on the photo (nose tip, eye corners, chin: checked on a 2x crop
// with the points drawn), a head pointing at the camera; a crop of plain
// background is not a face. Also the keypoint fallback when there is no mesh.
#include <cmath>
#include <cstdint>
#include <optional>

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

// On a stream the astronaut's face takes one mesh pass on the crop her
// previous frame left, and points at the camera as on a fresh look; a
// carried crop far from her keypoints' (0.25 of a side, kMaxCarriedCropMove)
// is not used.
TEST(FaceMeshPhotoTest, AFaceOnAStreamTakesOnePassOnItsCarriedCrop) {
  const cv::Mat image = cv::imread((core::DataDir() / "skimage/astronaut.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";
  auto mesh = face::FaceMesh::Create();
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  const HeadOrientation orientation(std::move(*mesh));
  // Her eyes and nose where MoveNet puts them (nose 222, 122), 35 px apart.
  core::Person person;
  person.at(core::KeypointId::kNose) = {222, 122, 0.9f};
  person.at(core::KeypointId::kRightEye) = {205, 108, 0.9f};
  person.at(core::KeypointId::kLeftEye) = {240, 108, 0.9f};
  const Pinhole camera{512 / 2 / std::tan(28.6 * CV_PI / 180.0), 256, 256};
  const AttentionConfig config;
  auto fresh = orientation.EstimateOnStream(image, person, camera, config, std::nullopt);
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  ASSERT_TRUE(fresh->attention && fresh->attention->head && fresh->next_crop);

  // The tracked look is one pass, on the carried crop itself.
  auto reference = face::FaceMesh::Create();
  ASSERT_TRUE(reference.ok());
  auto on_carried = (*reference)->Run(image, *fresh->next_crop);
  ASSERT_TRUE(on_carried.ok());
  const std::int64_t runs = orientation.MeshRuns();
  auto tracked = orientation.MeshOnStream(image, person, config, fresh->next_crop);
  ASSERT_TRUE(tracked.ok()) << tracked.status();
  EXPECT_EQ(orientation.MeshRuns() - runs, 1);
  ASSERT_TRUE(tracked->has_value());
  EXPECT_EQ((*tracked)->points, on_carried->points);
  auto look = orientation.EstimateOnStream(image, person, camera, config, fresh->next_crop);
  ASSERT_TRUE(look.ok()) << look.status();
  ASSERT_TRUE(look->attention && look->attention->head && look->next_crop);
  EXPECT_TRUE(look->attention->attending);
  // [deg] the carried crop is about the one a fresh look's landmarks give.
  EXPECT_NEAR(look->attention->head->off_camera_deg, fresh->attention->head->off_camera_deg, 3.0);

  // A crop a side away from her keypoints' is the wrong place: a fresh look.
  face::FaceCrop elsewhere = *fresh->next_crop;
  elsewhere.centre.x += elsewhere.side;
  auto moved = orientation.MeshOnStream(image, person, config, elsewhere);
  auto again = orientation.Mesh(image, person, config);
  ASSERT_TRUE(moved.ok() && again.ok());
  ASSERT_TRUE(moved->has_value() && again->has_value());
  EXPECT_EQ((*moved)->points, (*again)->points);
  EXPECT_NE((*moved)->points, on_carried->points);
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
