#include "pmf/geometry/posture.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "skeletons.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::Hide;
using testing::Set;
using testing::StandingFacingCamera;

constexpr int kImageHeight = 480;  // [px] tall enough that no test keypoint is on the border

PostureResult Classify(const core::Person& person, int image_height = kImageHeight) {
  return ClassifyPosture(person, image_height, PostureConfig{});
}

// Seated on a chair facing the camera: thighs point at the camera (knees just
// below the hips in the image), calves hang down. h = stature [px].
core::Person SittingFacingCamera(double cx = 320, double top = 60, double h = 400) {
  core::Person p = StandingFacingCamera(cx, top, h);
  const double hip_y = top + 0.47 * h;
  Set(p, KeypointId::kRightKnee, cx - 0.11 * h, hip_y + 0.05 * h);
  Set(p, KeypointId::kLeftKnee, cx + 0.11 * h, hip_y + 0.05 * h);
  Set(p, KeypointId::kRightAnkle, cx - 0.11 * h, hip_y + 0.29 * h);
  Set(p, KeypointId::kLeftAnkle, cx + 0.11 * h, hip_y + 0.29 * h);
  return p;
}

// Seated, seen from the side (facing image right): thighs horizontal.
core::Person SittingInProfile(double cx = 300, double top = 60, double h = 400) {
  core::Person p = StandingFacingCamera(cx, top, h);
  const double hip_y = top + 0.47 * h;
  for (auto id : {KeypointId::kLeftHip, KeypointId::kRightHip}) Set(p, id, cx, hip_y);
  for (auto id : {KeypointId::kLeftShoulder, KeypointId::kRightShoulder}) {
    Set(p, id, cx + 0.01 * h, top + 0.18 * h);
  }
  testing::SetNeck(p);
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee}) Set(p, id, cx + 0.245 * h, hip_y);
  for (auto id : {KeypointId::kLeftAnkle, KeypointId::kRightAnkle}) {
    Set(p, id, cx + 0.25 * h, hip_y + 0.245 * h);
  }
  return p;
}

TEST(PostureTest, StandingFacingTheCameraIsStanding) {
  const PostureResult r = Classify(StandingFacingCamera());
  EXPECT_EQ(r.posture, Posture::kStanding);
  EXPECT_GT(r.scores.standing, r.scores.sitting + 3.0);
  EXPECT_DOUBLE_EQ(r.scores.lying, 0.0);
}

TEST(PostureTest, StandingIsStandingAtAnyScale) {
  for (double stature_px : {60.0, 150.0, 400.0}) {
    EXPECT_EQ(Classify(StandingFacingCamera(320, 10, stature_px)).posture, Posture::kStanding)
        << stature_px;
  }
}

TEST(PostureTest, StandingWithTheBackToTheCameraIsStanding) {
  EXPECT_EQ(Classify(testing::StandingBackToCamera()).posture, Posture::kStanding);
}

TEST(PostureTest, WalkingWithOneKneeBentIsStanding) {
  core::Person p = StandingFacingCamera(320, 40, 400);
  // Swing leg: knee forward and up, foot behind.
  Set(p, KeypointId::kLeftKnee, 320 + 0.12 * 400, 40 + 0.69 * 400);
  Set(p, KeypointId::kLeftAnkle, 320 + 0.05 * 400, 40 + 0.90 * 400);
  EXPECT_EQ(Classify(p).posture, Posture::kStanding);
}

TEST(PostureTest, SittingFacingTheCameraIsSitting) {
  const PostureResult r = Classify(SittingFacingCamera());
  EXPECT_EQ(r.posture, Posture::kSitting);
  EXPECT_GT(r.scores.sitting, r.scores.standing + 2.0);
}

TEST(PostureTest, SittingInProfileIsSitting) {
  EXPECT_EQ(Classify(SittingInProfile()).posture, Posture::kSitting);
}

TEST(PostureTest, SittingWithKneesAboveTheHipsIsSitting) {
  // On a low sofa, knees up toward the camera (face-api sample2).
  core::Person p = SittingFacingCamera();
  const double hip_y = p.at(KeypointId::kLeftHip).y;
  Set(p, KeypointId::kRightKnee, 320 - 40, hip_y - 30);
  Set(p, KeypointId::kLeftKnee, 320 + 40, hip_y - 30);
  EXPECT_EQ(Classify(p).posture, Posture::kSitting);
}

TEST(PostureTest, CrouchingCountsAsSitting) {
  // Side view, facing image right: hips low over the heels, knees sharply bent.
  const double h = 400, cx = 300, ground = 440;
  core::Person p = StandingFacingCamera(cx, ground - 0.70 * h, h);
  for (auto id : {KeypointId::kLeftAnkle, KeypointId::kRightAnkle})
    Set(p, id, cx + 0.05 * h, ground);
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee}) {
    Set(p, id, cx + 0.22 * h, ground - 0.22 * h);
  }
  for (auto id : {KeypointId::kLeftHip, KeypointId::kRightHip}) Set(p, id, cx, ground - 0.15 * h);
  for (auto id : {KeypointId::kLeftShoulder, KeypointId::kRightShoulder}) {
    Set(p, id, cx + 0.08 * h, ground - 0.43 * h);
  }
  testing::SetNeck(p);
  const PostureResult r = Classify(p);
  EXPECT_EQ(r.posture, Posture::kSitting) << r.scores.standing << " " << r.scores.sitting;
}

TEST(PostureTest, LyingAcrossTheCameraAxisIsLying) {
  for (double angle : {std::numbers::pi / 2, -std::numbers::pi / 2, 1.3}) {
    const core::Person p = testing::Rotated(StandingFacingCamera(320, 40, 300), angle, 320, 200);
    const PostureResult r = Classify(p, 1000);
    EXPECT_EQ(r.posture, Posture::kLying) << angle;
    EXPECT_DOUBLE_EQ(r.scores.standing, 0.0) << angle;
  }
}

TEST(PostureTest, LyingAlongTheCameraAxisIsLying) {
  // Head away from a camera 1.1 m up, 3 m off: the torso shrinks to ~0.4 of the
  // shoulder width and the legs to stubs below it.
  core::Person p = StandingFacingCamera(320, 200, 300);
  const double neck_y = 254;
  Set(p, KeypointId::kRightShoulder, 320 - 39, neck_y);
  Set(p, KeypointId::kLeftShoulder, 320 + 39, neck_y);
  testing::SetNeck(p);
  Set(p, KeypointId::kNose, 320, neck_y - 8);
  for (auto [id, dx, dy] : {std::tuple{KeypointId::kRightHip, -28, 32},
                            {KeypointId::kLeftHip, 28, 32},
                            {KeypointId::kRightKnee, -27, 55},
                            {KeypointId::kLeftKnee, 27, 55},
                            {KeypointId::kRightAnkle, -27, 75},
                            {KeypointId::kLeftAnkle, 27, 75},
                            {KeypointId::kRightElbow, -45, 20},
                            {KeypointId::kLeftElbow, 45, 20},
                            {KeypointId::kRightWrist, -47, 35},
                            {KeypointId::kLeftWrist, 47, 35}}) {
    Set(p, id, 320 + dx, neck_y + dy);
  }
  const PostureResult r = Classify(p);
  EXPECT_EQ(r.posture, Posture::kLying) << r.scores.standing << " " << r.scores.sitting;
}

TEST(PostureTest, UpperBodyOnlyIsUndefined) {
  // Seen from 1 m: head, shoulders and arms; hips and legs out of frame.
  core::Person p = StandingFacingCamera(320, 20, 1400);
  for (auto id : {KeypointId::kLeftHip, KeypointId::kRightHip, KeypointId::kLeftKnee,
                  KeypointId::kRightKnee, KeypointId::kLeftAnkle, KeypointId::kRightAnkle}) {
    Hide(p, id);
  }
  const PostureResult r = Classify(p);
  EXPECT_EQ(r.posture, Posture::kUndefined);
  EXPECT_DOUBLE_EQ(r.scores.standing, 0.0);
  EXPECT_DOUBLE_EQ(r.scores.sitting, 0.0);
}

TEST(PostureTest, HipsWithoutKneesIsUndefined) {
  core::Person p = StandingFacingCamera();
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee, KeypointId::kLeftAnkle,
                  KeypointId::kRightAnkle}) {
    Hide(p, id);
  }
  EXPECT_EQ(Classify(p).posture, Posture::kUndefined);
}

TEST(PostureTest, GuessedLegsOnTheBottomBorderSayNothing) {
  // Cut at the hips (face-api sample6): MoveNet puts the unseen knees and
  // ankles on the bottom edge with low scores, which reads as a short leg.
  const int image_height = 300;
  core::Person p = StandingFacingCamera(320, 40, 560);
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee}) {
    Set(p, id, p.at(id).x, image_height - 8, /*score=*/0.12f);
  }
  for (auto id : {KeypointId::kLeftAnkle, KeypointId::kRightAnkle}) {
    Set(p, id, p.at(id).x, image_height - 4, /*score=*/0.11f);
  }
  const PostureResult r = Classify(p, image_height);
  EXPECT_EQ(r.posture, Posture::kUndefined) << r.scores.sitting;
  // The same knees with a confident score are believed.
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee}) p.at(id).score = 0.8f;
  EXPECT_GT(Classify(p, image_height).scores.sitting, 1.0);
}

TEST(PostureTest, LowScoreLegsCountLess) {
  core::Person p = SittingFacingCamera();
  const double confident = Classify(p).scores.sitting;
  for (auto id : {KeypointId::kLeftKnee, KeypointId::kRightKnee}) p.at(id).score = 0.15f;
  const double unsure = Classify(p).scores.sitting;
  EXPECT_LT(unsure, confident);
  EXPECT_GT(unsure, 0.0);
}

TEST(PostureTest, NoKeypointsIsUndefinedWithZeroScores) {
  const PostureResult r = Classify(core::Person{});
  EXPECT_EQ(r.posture, Posture::kUndefined);
  EXPECT_DOUBLE_EQ(r.scores.standing + r.scores.sitting + r.scores.lying, 0.0);
}

TEST(PostureTest, NonFiniteKeypointsNeverGiveAClass) {
  core::Person p = StandingFacingCamera();
  p.at(KeypointId::kLeftKnee).x = std::numeric_limits<float>::quiet_NaN();
  p.at(KeypointId::kRightKnee).y = std::numeric_limits<float>::infinity();
  const PostureResult r = Classify(p);
  EXPECT_TRUE(std::isfinite(r.scores.standing) && std::isfinite(r.scores.sitting) &&
              std::isfinite(r.scores.lying));
  for (auto id : {KeypointId::kNeck, KeypointId::kLeftHip, KeypointId::kRightHip}) {
    p.at(id).x = std::numeric_limits<float>::quiet_NaN();
  }
  EXPECT_EQ(Classify(p).posture, Posture::kUndefined);
}

TEST(PostureTest, ATieIsUndefinedEvenWithoutAMargin) {
  PostureConfig config;
  config.min_margin = 0.0;
  config.min_score = 0.0;
  EXPECT_EQ(ClassifyPosture(core::Person{}, kImageHeight, config).posture, Posture::kUndefined);
}

TEST(PostureTest, ConfigRejectsBadValues) {
  PostureConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.min_keypoint_score = 1.5f;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.edge_margin = 0.7;
  EXPECT_FALSE(config.Validate().ok());
  config = {};
  config.min_margin = -1;
  EXPECT_FALSE(config.Validate().ok());
}

TEST(PostureNameTest, NamesEveryClass) {
  EXPECT_EQ(PostureName(Posture::kStanding), "standing");
  EXPECT_EQ(PostureName(Posture::kSitting), "sitting");
  EXPECT_EQ(PostureName(Posture::kLying), "lying");
  EXPECT_EQ(PostureName(Posture::kUndefined), "undefined");
}

// The original rules, reproduced for measurement: what they get right and the
// failures reference.md lists.
TEST(OriginalPostureTest, StandingNeckInTopThirdIsStanding) {
  EXPECT_EQ(OriginalPosture(StandingFacingCamera(320, 40, 400), 480, 0.1f).posture,
            Posture::kStanding);
}

TEST(OriginalPostureTest, CloseUpperBodyIsCalledLyingByTheHeadRule) {
  // A face low in the image (someone sitting close to a standing camera):
  // the +6 "head below 2/3" rule fires although nobody lies.
  core::Person p = SittingFacingCamera(320, 330, 180);
  EXPECT_EQ(OriginalPosture(p, 480, 0.1f).posture, Posture::kLying);
  EXPECT_EQ(Classify(p, 480).posture, Posture::kSitting);
}

}  // namespace
}  // namespace pmf::geometry
