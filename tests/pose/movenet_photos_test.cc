// Real photos through the real converted MoveNet: how many people, and whether
// each labelled nose, wrist and ankle lands on that body part
// (labels/photos.txt says what a person sees, and the tolerance).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "photo_labels.h"
#include "pmf/core/paths.h"
#include "pmf/nn/concurrent_work.h"
#include "pmf/pose/movenet.h"

namespace pmf::pose {
namespace {

using testing::LabelledPhoto;
using testing::PhotoLabels;

const PhotoLabels& Labels() {
  static const PhotoLabels labels = [] {
    auto loaded = testing::LoadPhotoLabels(PMF_POSE_LABELS);
    if (!loaded.ok()) {
      ADD_FAILURE() << loaded.status();
      return PhotoLabels{};
    }
    return *loaded;
  }();
  return labels;
}

cv::Mat ReadPhoto(const std::string& file) {
  const std::string path = (core::DataDir() / file).string();
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty()) << "missing test photo " << path << "; run scripts/setup";
  return image;
}

std::unique_ptr<MoveNetDetector> MakeDetector(const MoveNetConfig& config = {}) {
  auto detector = MoveNetDetector::Create(config);
  EXPECT_TRUE(detector.ok()) << detector.status();
  return detector.ok() ? std::move(*detector) : nullptr;
}

// Every labelled point of every labelled person within the tolerance of the
// matching detection's keypoint.
void ExpectLabelledPointsFound(const LabelledPhoto& photo, const std::vector<core::Person>& people,
                               float tolerance_px) {
  const std::vector<int> match = testing::MatchByNose(photo.persons, people);
  for (std::size_t i = 0; i < photo.persons.size(); ++i) {
    const auto& labelled = photo.persons[i];
    ASSERT_GE(match[i], 0) << photo.file << ": nobody detected for the " << labelled.where
                           << " person";
    const core::Person& found = people[match[i]];
    for (const auto& point : labelled.points) {
      const core::Keypoint& keypoint = found.at(point.keypoint);
      const float error = std::hypot(keypoint.x - point.position.x, keypoint.y - point.position.y);
      EXPECT_LE(error, tolerance_px)
          << photo.file << ", " << labelled.where << " person, " << KeypointName(point.keypoint)
          << ": found at (" << keypoint.x << ", " << keypoint.y << "), labelled at ("
          << point.position.x << ", " << point.position.y << ")";
    }
  }
}

class MoveNetPhotoTest : public ::testing::TestWithParam<LabelledPhoto> {
 protected:
  static void SetUpTestSuite() { detector_ = MakeDetector().release(); }
  static void TearDownTestSuite() {
    delete detector_;
    detector_ = nullptr;
  }
  static MoveNetDetector* detector_;
};
MoveNetDetector* MoveNetPhotoTest::detector_ = nullptr;

TEST_P(MoveNetPhotoTest, CountsPeopleAndFindsTheirNoseWristsAndAnkles) {
  ASSERT_NE(detector_, nullptr);
  const LabelledPhoto& photo = GetParam();
  const cv::Mat image = ReadPhoto(photo.file);
  ASSERT_FALSE(image.empty());

  const auto people = detector_->Detect(image);

  ASSERT_TRUE(people.ok()) << people.status();
  EXPECT_EQ(static_cast<int>(people->size()), photo.people) << photo.file;
  ExpectLabelledPointsFound(photo, *people, static_cast<float>(Labels().tolerance * image.rows));
}

std::string PhotoName(const ::testing::TestParamInfo<LabelledPhoto>& info) {
  std::string name = info.param.file;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(LabelledPhotos, MoveNetPhotoTest, ::testing::ValuesIn(Labels().photos),
                         PhotoName);

const LabelledPhoto* FindPhoto(const std::string& file) {
  for (const auto& photo : Labels().photos) {
    if (photo.file == file) return &photo;
  }
  ADD_FAILURE() << "no labels for " << file;
  return nullptr;
}

// Twelve people in one frame: three labelled group photos side by side (5 + 4
// + 3 people), each resized to 1280 px high, the labels moved along. A 5375x1280
// strip letterboxed into the default 256x192 leaves people ~40 px tall, so
// this uses a wide input (1024x256), as a deployment for group shots would.
TEST(MoveNetGroupTest, TwelvePeopleInOneFrameComeBackAsTwelve) {
  constexpr int kStripHeight = 1280;
  LabelledPhoto strip;
  std::vector<cv::Mat> parts;
  int offset_x = 0;
  for (const char* file :
       {"face-api/sample5.jpg", "face-api/sample4.jpg", "face-api/sample1.jpg"}) {
    const LabelledPhoto* photo = FindPhoto(file);
    ASSERT_NE(photo, nullptr);
    const cv::Mat image = ReadPhoto(file);
    ASSERT_FALSE(image.empty());
    const double scale = static_cast<double>(kStripHeight) / image.rows;
    cv::Mat resized;
    cv::resize(image, resized, cv::Size(), scale, scale, cv::INTER_AREA);
    for (auto person : photo->persons) {
      for (auto& point : person.points) {
        point.position = {static_cast<float>(point.position.x * scale + offset_x),
                          static_cast<float>(point.position.y * scale)};
      }
      person.where = std::string(file) + " " + person.where;
      strip.persons.push_back(person);
    }
    strip.people += photo->people;
    offset_x += resized.cols;
    parts.push_back(resized);
  }
  cv::Mat image;
  cv::hconcat(parts, image);
  strip.file = "strip of sample5, sample4, sample1";
  MoveNetConfig config;
  config.input_width = 1024;
  config.input_height = 256;
  const auto detector = MakeDetector(config);
  ASSERT_NE(detector, nullptr);

  const auto people = detector->Detect(image);

  ASSERT_TRUE(people.ok()) << people.status();
  EXPECT_EQ(strip.people, 12);
  EXPECT_EQ(static_cast<int>(people->size()), 12);
  ExpectLabelledPointsFound(strip, *people, static_cast<float>(Labels().tolerance * kStripHeight));
}

TEST(MoveNetFrameTest, NeckIsTheMidShoulderPoint) {
  const auto detector = MakeDetector();
  ASSERT_NE(detector, nullptr);
  const cv::Mat image = ReadPhoto("opencv/messi5.jpg");
  ASSERT_FALSE(image.empty());
  const auto people = detector->Detect(image);
  ASSERT_TRUE(people.ok() && !people->empty());
  const core::Person& player = people->front();
  const auto& left = player.at(core::KeypointId::kLeftShoulder);
  const auto& right = player.at(core::KeypointId::kRightShoulder);
  EXPECT_NEAR(player.at(core::KeypointId::kNeck).x, (left.x + right.x) / 2, 1e-3);
  EXPECT_NEAR(player.at(core::KeypointId::kNeck).y, (left.y + right.y) / 2, 1e-3);
}

TEST(MoveNetFrameTest, EmptyCorridorHasNobody) {
  // A plain grey frame and a frame of noise: no people, no crash.
  const auto detector = MakeDetector();
  ASSERT_NE(detector, nullptr);
  cv::Mat grey(480, 640, CV_8UC3, cv::Scalar::all(128));
  cv::Mat noise(480, 640, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  EXPECT_TRUE(detector->Detect(grey)->empty());
  const auto noisy = detector->Detect(noise);
  ASSERT_TRUE(noisy.ok());
  EXPECT_TRUE(noisy->empty());
}

TEST(MoveNetFrameTest, KeypointsOfAPortraitFrameStayInTheFrame) {
  const auto detector = MakeDetector();
  ASSERT_NE(detector, nullptr);
  const cv::Mat photo = ReadPhoto("opencv/messi5.jpg");
  ASSERT_FALSE(photo.empty());
  cv::Mat portrait;
  cv::rotate(photo, portrait, cv::ROTATE_90_CLOCKWISE);
  const auto people = detector->Detect(portrait);
  ASSERT_TRUE(people.ok());
  for (const auto& person : *people) {
    EXPECT_GE(person.bbox.x, 0);
    EXPECT_GE(person.bbox.y, 0);
    EXPECT_LE(person.bbox.x + person.bbox.width, portrait.cols + 1e-3);
    EXPECT_LE(person.bbox.y + person.bbox.height, portrait.rows + 1e-3);
  }
}

// The far-people tiles and the second look's mosaics go through DetectEach:
// side by side on two copies when the frame runs alone, one after the other
// when another frame holds the other core. Either way each image must get
// the people Detect gives it alone.
void ExpectSamePeople(const std::vector<core::Person>& expected,
                      const std::vector<core::Person>& got, const std::string& what) {
  ASSERT_EQ(got.size(), expected.size()) << what;
  for (std::size_t p = 0; p < got.size(); ++p) {
    EXPECT_NEAR(got[p].score, expected[p].score, 1e-4) << what << ", person " << p;
    for (std::size_t k = 0; k < got[p].keypoints.size(); ++k) {
      EXPECT_NEAR(got[p].keypoints[k].x, expected[p].keypoints[k].x, 0.01) << what << ", " << p;
      EXPECT_NEAR(got[p].keypoints[k].y, expected[p].keypoints[k].y, 0.01) << what << ", " << p;
    }
  }
}

TEST(MoveNetDetectEachTest, EachImageGetsThePeopleDetectGivesItAloneInParallelOrInTurn) {
  MoveNetConfig config;
  config.instances = 2;
  // The same arithmetic as Detect's, so the people must match to 0.01 px.
  config.small_people_precision = MoveNetConfig::Precision::kFp32;
  const auto detector = MakeDetector(config);
  ASSERT_NE(detector, nullptr);
  std::vector<cv::Mat> images;
  for (const char* file : {"face-api/sample1.jpg", "opencv/messi5.jpg", "face-api/sample3.jpg"}) {
    images.push_back(ReadPhoto(file));
    ASSERT_FALSE(images.back().empty());
  }
  std::vector<std::vector<core::Person>> alone;
  for (const cv::Mat& image : images) {
    auto people = detector->Detect(image);
    ASSERT_TRUE(people.ok()) << people.status();
    ASSERT_FALSE(people->empty());
    alone.push_back(std::move(*people));
  }
  const auto side_by_side = detector->DetectEach(images);
  ASSERT_TRUE(side_by_side.ok()) << side_by_side.status();
  ASSERT_EQ(side_by_side->size(), images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    ExpectSamePeople(alone[i], (*side_by_side)[i], "side by side, image " + std::to_string(i));
  }
  // Two frames in flight: this one and another stream's.
  const nn::ConcurrentWork::Scope this_frame, other_frame;
  const auto in_turn = detector->DetectEach(images);
  ASSERT_TRUE(in_turn.ok()) << in_turn.status();
  for (std::size_t i = 0; i < images.size(); ++i) {
    ExpectSamePeople(alone[i], (*in_turn)[i], "in turn, image " + std::to_string(i));
  }
  EXPECT_TRUE(detector->DetectEach({})->empty());
}

float BoxCentreDistance(const core::Person& a, const core::Person& b) {
  return std::hypot(a.bbox.x + a.bbox.width / 2 - b.bbox.x - b.bbox.width / 2,
                    a.bbox.y + a.bbox.height / 2 - b.bbox.y - b.bbox.height / 2);
}

const core::Person& NearestPerson(const core::Person& to, const std::vector<core::Person>& among) {
  return *std::min_element(among.begin(), among.end(), [&](const auto& a, const auto& b) {
    return BoxCentreDistance(to, a) < BoxCentreDistance(to, b);
  });
}

// By default DetectEach (the passes for people seen small) runs int8 copies,
// Detect the float32 ones: each photo keeps its people, their keypoints
// within the tolerance of docs/pose-precision.md (median <= 2 px).
TEST(MoveNetDetectEachTest, Int8SmallPeopleCopiesKeepThePeopleOfTheFloat32Pass) {
  MoveNetConfig config;
  ASSERT_EQ(config.precision, MoveNetConfig::Precision::kFp32);
  ASSERT_EQ(config.small_people_precision, MoveNetConfig::Precision::kInt8);
  const auto detector = MakeDetector(config);
  ASSERT_NE(detector, nullptr);
  EXPECT_THAT(detector->ModelVersion(), ::testing::EndsWith("on xnnpack fp32, small people int8"));
  std::vector<cv::Mat> images;
  for (const char* file : {"face-api/sample1.jpg", "opencv/messi5.jpg"}) {
    images.push_back(ReadPhoto(file));
    ASSERT_FALSE(images.back().empty());
  }
  const auto small = detector->DetectEach(images);
  ASSERT_TRUE(small.ok()) << small.status();
  double largest_moved_px = 0.0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto whole = detector->Detect(images[i]);
    ASSERT_TRUE(whole.ok()) << whole.status();
    ASSERT_EQ((*small)[i].size(), whole->size()) << "image " << i;
    for (std::size_t p = 0; p < whole->size(); ++p) {
      // Nearly equal person scores may come back in the other order.
      const core::Person& same = NearestPerson((*whole)[p], (*small)[i]);
      std::vector<double> moved;
      for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
        const core::Keypoint& a = (*whole)[p].keypoints[k];
        const core::Keypoint& b = same.keypoints[k];
        if (a.score >= 0.1f) moved.push_back(std::hypot(a.x - b.x, a.y - b.y));
      }
      ASSERT_FALSE(moved.empty());
      std::nth_element(moved.begin(), moved.begin() + moved.size() / 2, moved.end());
      EXPECT_LE(moved[moved.size() / 2], 2.0) << "image " << i << ", person " << p;
      largest_moved_px = std::max(largest_moved_px, *std::max_element(moved.begin(), moved.end()));
    }
  }
  EXPECT_GT(largest_moved_px, 0.0) << "the small-people passes ran int8";
}

}  // namespace
}  // namespace pmf::pose
