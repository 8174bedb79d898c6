// The face mesh on XNNPACK (facemesh.xnn, what the server runs) against the
// same network's ONNX file through OpenCV 4.6 dnn (facemesh.onnx, the
// reference), both written by scripts/convert_facemesh.py from one reading of
// the tfjs graph: on the crops the head orientation stage cuts from MoveNet's
// eyes in the 20 photos of tests/pipeline/labels/head_orientation.txt, every
// landmark agrees within 0.1 px of the 192x192 input and the face flag within
// 0.001. Also: a missing or wrong model file is FAILED_PRECONDITION naming
// scripts/setup.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "face_photos.h"
#include "pmf/core/paths.h"
#include "pmf/face/face_mesh.h"
#include "pmf/face/face_mesh_opencv.h"
#include "pmf/social/head_orientation.h"

namespace pmf::face {
namespace {

using ::testing::HasSubstr;

// [px of the 192x192 input] largest landmark difference allowed, x, y and z.
// Both runtimes sum the same float32 products in different orders (XNNPACK's
// packed kernels, OpenCV's im2col and Winograd-free depthwise loops): a few
// thousandths of a pixel differ; a wrong layout, pad or slope moves points by
// pixels.
constexpr double kLandmarkTolerance = 0.1;
constexpr double kFlagTolerance = 1e-3;
// The head orientation set's photos (sources in its label file's header).
const std::vector<std::string> kPhotos = {
    "face-api/sample1.jpg",       "face-api/sample2.jpg",       "face-api/sample3.jpg",
    "face-api/sample4.jpg",       "face-api/sample5.jpg",       "face-api/sample6.jpg",
    "opencv/basketball1.png",     "opencv/basketball2.png",     "opencv/messi5.jpg",
    "dlib/faces/2007_007763.jpg", "dlib/faces/2008_001009.jpg", "dlib/faces/2008_001322.jpg",
    "dlib/faces/2008_002079.jpg", "dlib/faces/2008_002470.jpg", "dlib/faces/2008_002506.jpg",
    "dlib/faces/2008_004176.jpg", "dlib/faces/2008_007676.jpg", "dlib/faces/2009_004587.jpg",
    "skimage/astronaut.png",      "skimage/camera.png"};
// Measured: 66 crops, 58 of them taken for a face (flag >= 0.5); largest
// difference 0.0012 px, face flag 3e-6. Fewer crops would
// mean the pose stage or the crop changed, and the comparison with them.
constexpr int kMinCrops = 60;
constexpr int kMinFaces = 52;

TEST(FaceMeshXnnpackTest, LandmarksEqualOpenCvDnnsOnRealPhotoCrops) {
  auto mesh = FaceMesh::Create();
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  auto reference = OpenCvFaceMesh::Create();
  ASSERT_TRUE(reference.ok()) << reference.status();
  pose::MoveNetDetector* detector = testing::SharedPoseDetector();
  ASSERT_NE(detector, nullptr);
  const social::AttentionConfig config;
  int crops = 0, faces = 0;
  double worst = 0.0, worst_flag = 0.0;
  std::string worst_where;
  for (const std::string& file : kPhotos) {
    const cv::Mat image = testing::ReadPhoto(file);
    ASSERT_FALSE(image.empty());
    auto people = detector->Detect(image);
    ASSERT_TRUE(people.ok()) << people.status();
    for (const core::Person& person : *people) {
      const std::optional<FaceCrop> crop = social::MeshCropFromHead(person, config);
      if (!crop) continue;
      auto got = (*mesh)->Run(image, *crop);
      auto want = (*reference)->Run(image, *crop);
      ASSERT_TRUE(got.ok()) << got.status();
      ASSERT_TRUE(want.ok()) << want.status();
      ++crops;
      faces += want->face_flag >= config.mesh_min_face_flag;
      // Image px -> the network's px, where the tolerance is stated.
      const double to_input = kFaceMeshInputSide / static_cast<double>(crop->side);
      for (int i = 0; i < kFaceMeshPoints; ++i) {
        const cv::Point3f d = got->points[i] - want->points[i];
        const double diff = to_input * std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
        if (diff > worst) {
          worst = diff;
          worst_where = file + " landmark " + std::to_string(i);
        }
      }
      worst_flag = std::max(worst_flag, double{std::abs(got->face_flag - want->face_flag)});
    }
  }
  std::printf(
      "face mesh XNNPACK vs OpenCV dnn: %d crops (%d faces), largest landmark difference "
      "%.5f px of the 192x192 input (%s), face flag %.6f\n",
      crops, faces, worst, worst_where.c_str(), worst_flag);
  EXPECT_GE(crops, kMinCrops);
  EXPECT_GE(faces, kMinFaces);
  EXPECT_LE(worst, kLandmarkTolerance) << worst_where;
  EXPECT_LE(worst_flag, kFlagTolerance);
}

TEST(FaceMeshXnnpackTest, MissingOrWrongModelIsAFailedPreconditionNamingSetup) {
  const auto missing = FaceMesh::Create("/nonexistent/facemesh.xnn");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(missing.status().message(), HasSubstr("scripts/setup"));
  // MoveNet's flat file is a valid model, but not the mesh: no "mesh" output.
  const auto movenet =
      FaceMesh::Create((core::ModelsDir() / "movenet_multipose_lightning.xnn").string());
  EXPECT_EQ(movenet.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(movenet.status().message(), HasSubstr("scripts/setup"));
  const auto no_onnx = OpenCvFaceMesh::Create("/nonexistent/facemesh.onnx");
  EXPECT_EQ(no_onnx.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(no_onnx.status().message(), HasSubstr("scripts/setup"));
}

}  // namespace
}  // namespace pmf::face
