// The face box from head keypoints, on hand-built heads.
#include "pmf/face/keypoint_face_detector.h"

#include <gtest/gtest.h>

namespace pmf::face {
namespace {

using core::KeypointId;

// A frontal head: eyes `eye_distance` apart, ears 2x as far, nose below the eyes.
core::Person FrontalHead(float centre_x, float eyes_y, float eye_distance, float score = 0.8f) {
  core::Person person;
  person.at(KeypointId::kLeftEye) = {centre_x + eye_distance / 2, eyes_y, score};
  person.at(KeypointId::kRightEye) = {centre_x - eye_distance / 2, eyes_y, score};
  person.at(KeypointId::kLeftEar) = {centre_x + eye_distance, eyes_y + 0.2f * eye_distance, score};
  person.at(KeypointId::kRightEar) = {centre_x - eye_distance, eyes_y + 0.2f * eye_distance, score};
  person.at(KeypointId::kNose) = {centre_x, eyes_y + 0.6f * eye_distance, score};
  return person;
}

bool Inside(const core::Box& box, const core::Keypoint& point) {
  return point.x > box.x && point.x < box.x + box.width && point.y > box.y &&
         point.y < box.y + box.height;
}

TEST(FaceBoxFromHeadTest, SquareBoxAroundEyesAndNoseCentredOnTheFace) {
  const core::Person head = FrontalHead(/*centre_x=*/200, /*eyes_y=*/100, /*eye_distance=*/40);
  const auto face = FaceBoxFromHead(head, 0.1f);
  ASSERT_TRUE(face.has_value());
  EXPECT_FLOAT_EQ(face->box.width, face->box.height);
  EXPECT_NEAR(face->box.x + face->box.width / 2, 200.0f, 0.01f);
  EXPECT_GT(face->box.y + face->box.height / 2, 100.0f);  // the centre is below the eyes
  for (const KeypointId id : {KeypointId::kLeftEye, KeypointId::kRightEye, KeypointId::kNose}) {
    EXPECT_TRUE(Inside(face->box, head.at(id))) << KeypointName(id);
  }
  EXPECT_NEAR(face->confidence, 0.8f, 1e-6f);
}

TEST(FaceBoxFromHeadTest, ScalesWithTheHead) {
  const auto small = FaceBoxFromHead(FrontalHead(200, 100, /*eye_distance=*/20), 0.1f);
  const auto large = FaceBoxFromHead(FrontalHead(200, 100, /*eye_distance=*/40), 0.1f);
  ASSERT_TRUE(small && large);
  EXPECT_NEAR(large->box.width, 2.0f * small->box.width, 0.01f);
}

TEST(FaceBoxFromHeadTest, EarsAloneGiveABoxWhenAnEyeIsHidden) {
  core::Person head = FrontalHead(200, 100, 40);
  head.at(KeypointId::kLeftEye).score = 0.05f;
  const auto face = FaceBoxFromHead(head, 0.1f);
  ASSERT_TRUE(face.has_value());
  EXPECT_TRUE(Inside(face->box, head.at(KeypointId::kNose)));
}

TEST(FaceBoxFromHeadTest, TurnedHeadKeepsItsSizeFromTheEars) {
  core::Person frontal = FrontalHead(200, 100, 40);
  core::Person turned = frontal;
  // A 60-degree turn halves the eye distance; the ears still span the head.
  turned.at(KeypointId::kLeftEye).x = 210;
  turned.at(KeypointId::kRightEye).x = 190;
  const auto frontal_face = FaceBoxFromHead(frontal, 0.1f);
  const auto turned_face = FaceBoxFromHead(turned, 0.1f);
  ASSERT_TRUE(frontal_face && turned_face);
  EXPECT_GT(turned_face->box.width, 0.7f * frontal_face->box.width);
}

TEST(FaceBoxFromHeadTest, NoBoxFromOneEyeAndOneEar) {
  core::Person profile = FrontalHead(200, 100, 40);
  profile.at(KeypointId::kLeftEye).score = 0.0f;
  profile.at(KeypointId::kLeftEar).score = 0.0f;
  EXPECT_FALSE(FaceBoxFromHead(profile, 0.1f).has_value());
  EXPECT_FALSE(FaceBoxFromHead(core::Person{}, 0.1f).has_value());
}

TEST(KeypointFaceDetectorTest, OneBoxPerPersonWithAHeadTaggedWithItsIndex) {
  std::vector<core::Person> people = {FrontalHead(100, 100, 30), core::Person{},
                                      FrontalHead(400, 120, 30)};
  KeypointFaceDetector detector(/*min_keypoint_score=*/0.1f);
  const cv::Mat frame(480, 640, CV_8UC3, cv::Scalar::all(0));
  auto faces = detector.Detect(frame, people);
  ASSERT_TRUE(faces.ok()) << faces.status();
  ASSERT_EQ(faces->size(), 2u);
  EXPECT_EQ((*faces)[0].person_index, 0);
  EXPECT_EQ((*faces)[1].person_index, 2);
}

TEST(KeypointFaceDetectorTest, DropsAHeadOutsideTheImage) {
  std::vector<core::Person> people = {FrontalHead(/*centre_x=*/-500, 100, 30)};
  KeypointFaceDetector detector(0.1f);
  auto faces = detector.Detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), people);
  ASSERT_TRUE(faces.ok()) << faces.status();
  EXPECT_TRUE(faces->empty());
}

}  // namespace
}  // namespace pmf::face
