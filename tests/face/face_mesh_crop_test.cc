// The face mesh's crop and its way back (face_mesh.h), without the network:
// what the 192x192 input shows of a drawn image, where a point of the input
// lands in the image for a turned crop, and the crops that are refused.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pmf/face/face_mesh.h"

namespace pmf::face {
namespace {

constexpr float kPi = 3.14159265f;

TEST(FaceMeshCropTest, TheInputShowsTheCropScaledTo192) {
  // A white 40x40 square centred at (100, 80) of a black image; a crop of
  // side 80 there puts it in the middle half of the input.
  cv::Mat image(200, 300, CV_8UC3, cv::Scalar::all(0));
  cv::rectangle(image, cv::Rect(80, 60, 40, 40), cv::Scalar::all(255), cv::FILLED);
  auto input = CutFaceMeshInput(image, {.centre = {100, 80}, .side = 80, .angle_rad = 0});
  ASSERT_TRUE(input.ok()) << input.status();
  ASSERT_EQ(input->size(), cv::Size(kFaceMeshInputSide, kFaceMeshInputSide));
  ASSERT_EQ(input->type(), CV_8UC3);
  EXPECT_EQ(input->at<cv::Vec3b>(96, 96), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(input->at<cv::Vec3b>(60, 60), cv::Vec3b(255, 255, 255));  // 48..144 is the square
  EXPECT_EQ(input->at<cv::Vec3b>(40, 96), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(input->at<cv::Vec3b>(96, 150), cv::Vec3b(0, 0, 0));
}

TEST(FaceMeshCropTest, PartsOutsideTheImageAreBlack) {
  const cv::Mat image(100, 100, CV_8UC3, cv::Scalar(10, 120, 230));
  auto input = CutFaceMeshInput(image, {.centre = {0, 0}, .side = 100, .angle_rad = 0});
  ASSERT_TRUE(input.ok());
  EXPECT_EQ(input->at<cv::Vec3b>(20, 20), cv::Vec3b(0, 0, 0));  // image (-40, -40)
  EXPECT_EQ(input->at<cv::Vec3b>(150, 150), cv::Vec3b(10, 120, 230));
}

TEST(FaceMeshCropTest, PointsComeBackThroughTheTurnedCrop) {
  // A crop turned by 90 degrees: the input's right (+x) is the image's down
  // (+y) when the eye line points down the image. Side 96 = half scale.
  const FaceCrop crop{.centre = {200, 150}, .side = 96, .angle_rad = kPi / 2};
  std::vector<float> mesh(3 * kFaceMeshPoints, 0.0f);
  mesh[0] = 96, mesh[1] = 96, mesh[2] = 10;   // point 0: the input's centre
  mesh[3] = 136, mesh[4] = 96, mesh[5] = -8;  // point 1: 40 px to the input's right
  const FaceMeshResult result = FaceMeshToImage(mesh.data(), 0.75f, crop);
  EXPECT_FLOAT_EQ(result.face_flag, 0.75f);
  EXPECT_NEAR(result.points[0].x, 200, 1e-3);
  EXPECT_NEAR(result.points[0].y, 150, 1e-3);
  EXPECT_NEAR(result.points[0].z, 5, 1e-4);  // depth scaled as x and y: 96 / 192
  EXPECT_NEAR(result.points[1].x, 200, 1e-3);
  EXPECT_NEAR(result.points[1].y, 170, 1e-3);  // 40 input px = 20 image px, turned down
  EXPECT_NEAR(result.points[1].z, -4, 1e-4);
}

TEST(FaceMeshCropTest, BadImagesAndCropsAreRefused) {
  const cv::Mat image(100, 100, CV_8UC3, cv::Scalar::all(128));
  for (const FaceCrop& crop :
       {FaceCrop{.centre = {50, 50}, .side = 0}, FaceCrop{.centre = {50, 50}, .side = 1},
        FaceCrop{.centre = {50, 50}, .side = std::nanf("")},
        FaceCrop{.centre = {INFINITY, 50}, .side = 40},
        FaceCrop{.centre = {50, 50}, .side = 40, .angle_rad = NAN},
        // Finite but absurd (a damaged keypoint): OpenCV's fixed-point warp
        // would wrap and read image pixels into an all-outside crop.
        FaceCrop{.centre = {1e30f, -1e30f}, .side = 40},
        FaceCrop{.centre = {50, 50}, .side = 1e20f}}) {
    EXPECT_EQ(CutFaceMeshInput(image, crop).status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(CutFaceMeshInput(cv::Mat(), {.centre = {0, 0}, .side = 40}).status().code(),
            absl::StatusCode::kInvalidArgument);
  const cv::Mat gray(100, 100, CV_8UC1, cv::Scalar::all(0));
  EXPECT_EQ(CutFaceMeshInput(gray, {.centre = {50, 50}, .side = 40}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::face
