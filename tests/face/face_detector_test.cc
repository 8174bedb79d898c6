// The detector factory, its config and the box-to-person rule, on hand-built
// people; the dlib HOG and OpenCV Haar detectors on images without faces.
#include "pmf/face/face_detector.h"

#include <gtest/gtest.h>

namespace pmf::face {
namespace {

using Kind = FaceDetectorConfig::Kind;

core::Person PersonWithHead(float nose_x, float nose_y, float score = 0.9f) {
  core::Person person;
  person.at(core::KeypointId::kNose) = {nose_x, nose_y, score};
  person.at(core::KeypointId::kLeftEye) = {nose_x + 10, nose_y - 10, score};
  person.at(core::KeypointId::kRightEye) = {nose_x - 10, nose_y - 10, score};
  return person;
}

TEST(FaceDetectorConfigTest, DefaultsAreValidAndUseTheKeypoints) {
  const FaceDetectorConfig config;
  EXPECT_TRUE(config.Validate().ok());
  EXPECT_EQ(config.kind, Kind::kKeypoints);
  EXPECT_EQ(config.upsample, 1);                    // face_recognition's default
  EXPECT_DOUBLE_EQ(config.haar_scale_factor, 1.3);  // original
  EXPECT_EQ(config.haar_min_neighbors, 5);          // original
}

TEST(FaceDetectorConfigTest, RejectsOutOfRangeValues) {
  FaceDetectorConfig config;
  config.upsample = 3;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.haar_scale_factor = 1.0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.min_keypoint_score = -0.1f;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.haar_min_neighbors = -1;
  EXPECT_EQ(CreateFaceDetector(config).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FaceDetectorConfigTest, KindNamesRoundTrip) {
  for (const Kind kind : {Kind::kKeypoints, Kind::kHog, Kind::kCnn, Kind::kHaar}) {
    auto parsed = ParseKind(KindName(kind));
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, kind);
  }
  EXPECT_EQ(ParseKind("mtcnn").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PersonWithHeadInTest, PicksThePersonWhoseHeadIsInTheBox) {
  const std::vector<core::Person> people = {PersonWithHead(100, 100), PersonWithHead(300, 100)};
  EXPECT_EQ(PersonWithHeadIn({250, 50, 100, 100}, people, 0.1f), 1);
  EXPECT_EQ(PersonWithHeadIn({50, 50, 100, 100}, people, 0.1f), 0);
  EXPECT_EQ(PersonWithHeadIn({500, 50, 100, 100}, people, 0.1f), -1);
}

TEST(PersonWithHeadInTest, IgnoresKeypointsAtOrBelowTheScoreThreshold) {
  const std::vector<core::Person> people = {PersonWithHead(100, 100, /*score=*/0.1f)};
  EXPECT_EQ(PersonWithHeadIn({50, 50, 100, 100}, people, 0.1f), -1);
}

TEST(PersonWithHeadInTest, MostKeypointsInsideWins) {
  // Person 0 has only its nose in the box, person 1 nose and both eyes.
  std::vector<core::Person> people = {PersonWithHead(100, 100), PersonWithHead(130, 130)};
  const core::Box box{95, 95, 50, 50};
  EXPECT_EQ(PersonWithHeadIn(box, people, 0.1f), 1);
}

class ImageDetectorTest : public ::testing::TestWithParam<Kind> {};

TEST_P(ImageDetectorTest, FindsNoFaceInAFlatImage) {
  FaceDetectorConfig config;
  config.kind = GetParam();
  auto detector = CreateFaceDetector(config);
  ASSERT_TRUE(detector.ok()) << detector.status();
  const cv::Mat flat(240, 320, CV_8UC3, cv::Scalar(90, 120, 150));
  auto faces = (*detector)->Detect(flat, {});
  ASSERT_TRUE(faces.ok()) << faces.status();
  EXPECT_TRUE(faces->empty());
}

TEST_P(ImageDetectorTest, RejectsEmptyAndGreyImages) {
  FaceDetectorConfig config;
  config.kind = GetParam();
  auto detector = CreateFaceDetector(config);
  ASSERT_TRUE(detector.ok()) << detector.status();
  EXPECT_EQ((*detector)->Detect(cv::Mat(), {}).status().code(), absl::StatusCode::kInvalidArgument);
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ((*detector)->Detect(grey, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

// kCnn needs the model file: tests/face/face_detectors_photo_test.cc.
INSTANTIATE_TEST_SUITE_P(NoModelFile, ImageDetectorTest,
                         ::testing::Values(Kind::kKeypoints, Kind::kHog, Kind::kHaar),
                         [](const auto& info) { return std::string(KindName(info.param)); });

TEST(FaceDetectorFactoryTest, MissingCnnModelIsAFailedPreconditionNamingSetup) {
  FaceDetectorConfig config;
  config.kind = Kind::kCnn;
  config.cnn_model_path = "/nonexistent/mmod_human_face_detector.dat";
  auto detector = CreateFaceDetector(config);
  EXPECT_EQ(detector.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(detector.status().message().find("scripts/setup"), std::string::npos);
}

TEST(FaceDetectorFactoryTest, NamesItsKind) {
  for (const Kind kind : {Kind::kKeypoints, Kind::kHog, Kind::kHaar}) {
    FaceDetectorConfig config;
    config.kind = kind;
    auto detector = CreateFaceDetector(config);
    ASSERT_TRUE(detector.ok()) << detector.status();
    EXPECT_EQ((*detector)->Name(), KindName(kind));
  }
}

}  // namespace
}  // namespace pmf::face
