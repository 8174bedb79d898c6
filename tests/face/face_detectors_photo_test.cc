// Every detector on a real group photo (face-api sample1.jpg, three women):
// a face box on each labelled nose, tagged with the right person; and dlib's
// embedding telling the three women apart across crops and scales.
//
// The people come from the real pose stage (pmf::pose::MoveNetDetector), as
// in the pipeline: the keypoint detector needs them, the others use them for
// FaceBox::person_index.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "face_photos.h"
#include "pmf/face/face_detector.h"
#include "pmf/face/keypoint_face_detector.h"

namespace pmf::face {
namespace {

using Kind = FaceDetectorConfig::Kind;
using testing::Contains;
using testing::Sample1Noses;

// The detected person whose nose is nearest `nose`, or -1 beyond 50 px.
int PersonAt(const std::vector<core::Person>& people, cv::Point2f nose) {
  int best = -1;
  float best_distance = 50.0f;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const core::Keypoint& found = people[i].at(core::KeypointId::kNose);
    const float distance = std::hypot(found.x - nose.x, found.y - nose.y);
    if (distance < best_distance) {
      best = static_cast<int>(i);
      best_distance = distance;
    }
  }
  return best;
}

std::optional<FaceBox> FaceOn(const std::vector<FaceBox>& faces, cv::Point2f nose) {
  for (const FaceBox& face : faces) {
    if (Contains(face.box, nose)) return face;
  }
  return std::nullopt;
}

class Sample1Test : public ::testing::Test {
 protected:
  void SetUp() override {
    image_ = testing::ReadPhoto("face-api/sample1.jpg");
    ASSERT_FALSE(image_.empty());
    pose::MoveNetDetector* pose = testing::SharedPoseDetector();
    ASSERT_NE(pose, nullptr);
    auto people = pose->Detect(image_);
    ASSERT_TRUE(people.ok()) << people.status();
    people_ = std::move(*people);
  }
  cv::Mat image_;
  std::vector<core::Person> people_;
};

class Sample1DetectorTest : public Sample1Test, public ::testing::WithParamInterface<Kind> {};

// Which labelled noses each detector finds. OpenCV's frontal Haar cascade
// finds only the left woman: the middle one looks down with her head tilted,
// the right one tilts hers ~30 degrees, and the cascade misses both at every
// setting tried (scale 1.05-1.3, min neighbours 3-5, equalised histogram).
std::vector<bool> ExpectedFound(Kind kind) {
  if (kind == Kind::kHaar) return {true, false, false};
  return {true, true, true};
}

TEST_P(Sample1DetectorTest, FindsAFaceOnEachLabelledNoseTaggedWithThatPerson) {
  FaceDetectorConfig config;
  config.kind = GetParam();
  // The faces here are 150-250 px: no need to upsample a 1920x1280 photo
  // (the CNN at upsample 1 would work on 3840x2560 and take many seconds).
  config.upsample = 0;
  auto detector = CreateFaceDetector(config);
  ASSERT_TRUE(detector.ok()) << detector.status();
  auto faces = (*detector)->Detect(image_, people_);
  ASSERT_TRUE(faces.ok()) << faces.status();
  std::cout << (*detector)->Name() << " on sample1: " << faces->size() << " faces\n";
  for (const FaceBox& face : *faces) {
    std::cout << std::fixed << std::setprecision(1) << "  box (" << face.box.x << ", " << face.box.y
              << ") " << face.box.width << "x" << face.box.height << " confidence "
              << std::setprecision(3) << face.confidence << " person " << face.person_index << "\n";
  }
  const std::vector<bool> expected = ExpectedFound(GetParam());
  for (std::size_t i = 0; i < Sample1Noses().size(); ++i) {
    const cv::Point2f nose = Sample1Noses()[i];
    const std::optional<FaceBox> face = FaceOn(*faces, nose);
    EXPECT_EQ(face.has_value(), expected[i])
        << (*detector)->Name() << ": face box on the nose at " << nose;
    if (!face) continue;
    EXPECT_EQ(face->person_index, PersonAt(people_, nose))
        << (*detector)->Name() << ": face on the nose at " << nose;
  }
  // HOG and Haar also fire on the cartoon face of the right woman's badge
  // (around (1500, 600)): no head keypoint there, so it belongs to nobody.
  for (const FaceBox& face : *faces) {
    bool on_a_nose = false;
    for (const cv::Point2f nose : Sample1Noses()) on_a_nose = on_a_nose || Contains(face.box, nose);
    if (!on_a_nose) {
      EXPECT_EQ(face.person_index, -1)
          << (*detector)->Name() << ": box at (" << face.box.x << ", " << face.box.y << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, Sample1DetectorTest,
                         ::testing::Values(Kind::kKeypoints, Kind::kHog, Kind::kCnn, Kind::kHaar),
                         [](const auto& info) { return std::string(KindName(info.param)); });

TEST_F(Sample1Test, CnnRejectsAGreyImage) {
  FaceDetectorConfig config;
  config.kind = Kind::kCnn;
  auto detector = CreateFaceDetector(config);
  ASSERT_TRUE(detector.ok()) << detector.status();
  cv::Mat grey;
  cv::cvtColor(image_, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ((*detector)->Detect(grey, people_).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*detector)->Detect(cv::Mat(), {}).status().code(), absl::StatusCode::kInvalidArgument);
}

// Embeddings of the three women: the keypoint detector's box on the full photo
// and on a crop of it at 0.6 scale (people re-detected there by the pose stage).
std::vector<Embedding> WomenEmbeddings(const cv::Mat& image,
                                       const std::vector<cv::Point2f>& noses) {
  std::vector<Embedding> embeddings;
  auto people = testing::SharedPoseDetector()->Detect(image);
  EXPECT_TRUE(people.ok()) << people.status();
  if (!people.ok()) return embeddings;
  KeypointFaceDetector detector(0.1f);
  auto faces = detector.Detect(image, *people);
  EXPECT_TRUE(faces.ok()) << faces.status();
  if (!faces.ok()) return embeddings;
  for (const cv::Point2f nose : noses) {
    const std::optional<FaceBox> face = FaceOn(*faces, nose);
    EXPECT_TRUE(face.has_value()) << "no face on the nose at " << nose;
    if (!face) return {};
    auto observation = testing::SharedEmbedder()->Embed(image, face->box);
    EXPECT_TRUE(observation.ok()) << observation.status();
    if (!observation.ok()) return {};
    embeddings.push_back(observation->embedding);
  }
  return embeddings;
}

TEST_F(Sample1Test, SameWomanMatchesAcrossCropAndScaleOthersDoNot) {
  ASSERT_NE(testing::SharedEmbedder(), nullptr);
  const cv::Rect crop(200, 0, 1600, 1100);
  constexpr double kScale = 0.6;
  cv::Mat smaller;
  cv::resize(image_(crop), smaller, cv::Size(), kScale, kScale, cv::INTER_AREA);
  std::vector<cv::Point2f> moved;
  for (const cv::Point2f nose : Sample1Noses()) {
    moved.push_back((nose - cv::Point2f(crop.tl())) * static_cast<float>(kScale));
  }
  const std::vector<Embedding> full = WomenEmbeddings(image_, Sample1Noses());
  const std::vector<Embedding> cropped = WomenEmbeddings(smaller, moved);
  ASSERT_EQ(full.size(), 3u);
  ASSERT_EQ(cropped.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      const float distance = Distance(full[i], cropped[j]);
      std::cout << std::fixed << std::setprecision(3) << "woman " << i << " full vs woman " << j
                << " cropped x0.6: " << distance << "\n";
      if (i == j) {
        EXPECT_LT(distance, kSamePersonDistance) << "woman " << i;
      } else {
        EXPECT_GT(distance, kSamePersonDistance) << "women " << i << ", " << j;
        EXPECT_GT(Distance(full[i], full[j]), kSamePersonDistance) << "women " << i << ", " << j;
      }
    }
  }
}

// How dlib's HOG box sits on MoveNet's head keypoints: the numbers behind the
// constants of keypoint_face_detector.cc (printed, and loosely checked).
TEST(KeypointBoxFitTest, KeypointBoxesMatchHogBoxesOnFrontalFaces) {
  pose::MoveNetDetector* pose = testing::SharedPoseDetector();
  ASSERT_NE(pose, nullptr);
  FaceDetectorConfig config;
  config.kind = Kind::kHog;
  config.upsample = 0;
  auto hog = CreateFaceDetector(config);
  ASSERT_TRUE(hog.ok()) << hog.status();
  double side_sum = 0, below_sum = 0, ears_sum = 0, iou_sum = 0;
  int faces_seen = 0, with_ears = 0;
  for (int i = 1; i <= 6; ++i) {
    const cv::Mat image = testing::ReadPhoto("face-api/sample" + std::to_string(i) + ".jpg");
    ASSERT_FALSE(image.empty());
    auto people = pose->Detect(image);
    ASSERT_TRUE(people.ok()) << people.status();
    auto faces = (*hog)->Detect(image, *people);
    ASSERT_TRUE(faces.ok()) << faces.status();
    for (const FaceBox& face : *faces) {
      if (face.person_index < 0) continue;
      const core::Person& person = (*people)[face.person_index];
      const core::Keypoint& left = person.at(core::KeypointId::kLeftEye);
      const core::Keypoint& right = person.at(core::KeypointId::kRightEye);
      if (left.score <= 0.1f || right.score <= 0.1f) continue;
      const float eyes = std::hypot(left.x - right.x, left.y - right.y);
      side_sum += face.box.width / eyes;
      below_sum += (face.box.y + face.box.height / 2 - (left.y + right.y) / 2) / eyes;
      const core::Keypoint& left_ear = person.at(core::KeypointId::kLeftEar);
      const core::Keypoint& right_ear = person.at(core::KeypointId::kRightEar);
      if (left_ear.score > 0.1f && right_ear.score > 0.1f) {
        ears_sum += std::hypot(left_ear.x - right_ear.x, left_ear.y - right_ear.y) / eyes;
        ++with_ears;
      }
      const std::optional<FaceBox> from_keypoints = FaceBoxFromHead(person, 0.1f);
      if (from_keypoints) {
        const cv::Rect2f a(face.box.x, face.box.y, face.box.width, face.box.height);
        const cv::Rect2f b(from_keypoints->box.x, from_keypoints->box.y, from_keypoints->box.width,
                           from_keypoints->box.height);
        iou_sum += (a & b).area() / (a | b).area();
      }
      ++faces_seen;
    }
  }
  ASSERT_GE(faces_seen, 10);
  const double iou = iou_sum / faces_seen;
  std::cout << std::fixed << std::setprecision(3) << faces_seen
            << " HOG faces on face-api sample1-6 with both eyes seen: box side / eye distance "
            << side_sum / faces_seen << ", box centre below the eyes / eye distance "
            << below_sum / faces_seen << ", ear distance / eye distance "
            << (with_ears ? ears_sum / with_ears : 0.0) << " (" << with_ears
            << " with both ears); mean IoU of the keypoint box with the HOG box " << iou << "\n";
  EXPECT_GT(iou, 0.6);
}

}  // namespace
}  // namespace pmf::face
