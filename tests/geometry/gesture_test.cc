#include "pmf/geometry/gesture.h"

#include <gtest/gtest.h>

#include "skeletons.h"

namespace pmf::geometry {
namespace {

using core::KeypointId;
using testing::Hide;
using testing::Set;

constexpr double kCx = 320;  // [px] body centre column
constexpr double kTop = 40;  // [px] top of the head
constexpr double kH = 400;   // [px] stature

// Puts an arm's elbow and wrist at offsets from the body centre in statures
// (x right, y down from the top of the head).
void PlaceArm(core::Person& p, KeypointId elbow, KeypointId wrist, double elbow_dx, double elbow_fy,
              double wrist_dx, double wrist_fy) {
  Set(p, elbow, kCx + elbow_dx * kH, kTop + elbow_fy * kH);
  Set(p, wrist, kCx + wrist_dx * kH, kTop + wrist_fy * kH);
}

core::Person Facing() { return testing::StandingFacingCamera(kCx, kTop, kH); }
core::Person Back() { return testing::StandingBackToCamera(kCx, kTop, kH); }

ArmGestures Classify(const core::Person& p) { return ClassifyGestures(p, GestureConfig{}); }

TEST(GestureTest, ArmsDownAreUndefined) {
  const ArmGestures g = Classify(Facing());
  EXPECT_EQ(g.left_arm, Gesture::kUndefined);
  EXPECT_EQ(g.right_arm, Gesture::kUndefined);
}

TEST(GestureTest, RightArmPointsToImageLeft) {
  // Facing the camera the right shoulder is on image left (x = -0.13 H).
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.28, 0.19, -0.43, 0.20);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.right_arm, Gesture::kPointingLeft);
  EXPECT_EQ(g.left_arm, Gesture::kUndefined);
}

TEST(GestureTest, LeftArmPointsToImageRight) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, 0.28, 0.19, 0.43, 0.20);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.left_arm, Gesture::kPointingRight);
  EXPECT_EQ(g.right_arm, Gesture::kUndefined);
}

TEST(GestureTest, RightArmPointsAcrossTheBodyToImageRight) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, 0.02, 0.21, 0.17, 0.22);
  EXPECT_EQ(Classify(p).right_arm, Gesture::kPointingRight);
}

TEST(GestureTest, LeftArmPointsAcrossTheBodyToImageLeft) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, -0.02, 0.21, -0.17, 0.22);
  EXPECT_EQ(Classify(p).left_arm, Gesture::kPointingLeft);
}

TEST(GestureTest, PointingSeenFromBehindNamesTheImageSide) {
  // Back to the camera the left shoulder is on image left.
  core::Person p = Back();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, -0.28, 0.19, -0.43, 0.20);
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, 0.28, 0.19, 0.43, 0.20);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.left_arm, Gesture::kPointingLeft);
  EXPECT_EQ(g.right_arm, Gesture::kPointingRight);
}

TEST(GestureTest, SharplyBentArmIsNotPointing) {
  // Elbow and wrist both out to the left, forearm horizontal: the original
  // rule calls this pointing; the arm is folded, reach 72% of its length.
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.25, 0.33, -0.35, 0.25);
  EXPECT_EQ(Classify(p).right_arm, Gesture::kUndefined);
}

TEST(GestureTest, RaisedRightHandCalls) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.20, 0.15, -0.21, 0.02);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.right_arm, Gesture::kCall);
  EXPECT_EQ(g.left_arm, Gesture::kUndefined);
}

TEST(GestureTest, RaisedLeftHandCalls) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, 0.20, 0.15, 0.21, 0.02);
  EXPECT_EQ(Classify(p).left_arm, Gesture::kCall);
}

TEST(GestureTest, BothHandsRaisedBothCall) {
  core::Person p = Back();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, -0.20, 0.15, -0.21, 0.02);
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, 0.20, 0.15, 0.21, 0.02);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.left_arm, Gesture::kCall);
  EXPECT_EQ(g.right_arm, Gesture::kCall);
}

TEST(GestureTest, ElbowAboveTheNoseCallsWithTheWristBelowTheShoulderLine) {
  // Original: forearm vertical and the elbow above the nose.
  core::Person p = Facing();
  Set(p, KeypointId::kRightShoulder, kCx - 0.13 * kH, kTop + 0.10 * kH);
  testing::SetNeck(p);
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.22, 0.06, -0.22, -0.06);
  EXPECT_EQ(Classify(p).right_arm, Gesture::kCall);
}

TEST(GestureTest, HandsHeldAtShoulderHeightDoNotCall) {
  // Holding a ball in front of the chest: the wrist just reaches the shoulder
  // line (opencv basketball1.png: 2 px above it).
  core::Person p = Facing();
  const double shoulder_y = p.at(KeypointId::kRightShoulder).y;
  Set(p, KeypointId::kRightElbow, kCx - 0.10 * kH, kTop + 0.33 * kH);
  Set(p, KeypointId::kRightWrist, kCx - 0.02 * kH, shoulder_y - 2);
  EXPECT_EQ(Classify(p).right_arm, Gesture::kUndefined);
}

TEST(GestureTest, AHandAtTheFaceIsNoCallButOneRaisedBesideTheHeadIs) {
  struct Case {
    const char* what;
    double elbow_dx, elbow_fy, wrist_dx, wrist_fy;  // [statures] as PlaceArm
    Gesture expected;
  };
  for (const Case& c : {
           // face-api sample2.jpg's left woman, a finger at her lips: forearm
           // up, the wrist above the shoulder line, below the eyes, by the chin.
           Case{"a hand at the mouth", -0.14, 0.20, -0.04, 0.09, Gesture::kUndefined},
           // The same height, out to the side by a forearm.
           Case{"a hand raised beside the chin", -0.24, 0.20, -0.25, 0.09, Gesture::kCall},
           // The elbow above the shoulder, the wrist by the ear below the eyes.
           Case{"a hand by the ear on a raised elbow", -0.10, 0.15, -0.07, 0.06, Gesture::kCall},
       }) {
    core::Person p = Facing();
    PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, c.elbow_dx, c.elbow_fy,
             c.wrist_dx, c.wrist_fy);
    EXPECT_EQ(Classify(p).right_arm, c.expected) << c.what;
  }
}

TEST(GestureTest, HangingForearmDoesNotCall) {
  // Vertical forearm hanging below the elbow, elbow raised to the side.
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.30, 0.05, -0.31, 0.20);
  EXPECT_NE(Classify(p).right_arm, Gesture::kCall);
}

TEST(GestureTest, ArmsCrossedOverTheChestAreCrossedOnBothArms) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.14, 0.33, 0.07, 0.30);
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, 0.14, 0.33, -0.07, 0.31);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.left_arm, Gesture::kCrossed);
  EXPECT_EQ(g.right_arm, Gesture::kCrossed);
}

TEST(GestureTest, ArmsCrossedSeenFromBehindAreCrossed) {
  core::Person p = Back();
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, -0.14, 0.33, 0.07, 0.30);
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, 0.14, 0.33, -0.07, 0.31);
  EXPECT_EQ(Classify(p).left_arm, Gesture::kCrossed);
}

TEST(GestureTest, HandsTogetherInFrontAreNotCrossed) {
  // Wrists inside the shoulders but not past the midline: the original rule
  // says crossed.
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.15, 0.36, -0.03, 0.45);
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, 0.15, 0.36, 0.03, 0.45);
  const ArmGestures g = Classify(p);
  EXPECT_EQ(g.left_arm, Gesture::kUndefined);
  EXPECT_EQ(g.right_arm, Gesture::kUndefined);
}

TEST(GestureTest, HandsClaspedBelowTheHipsAreNotCrossed) {
  // Wrists past the midline but below the hips (hip line at 0.47 H).
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.12, 0.37, 0.03, 0.52);
  PlaceArm(p, KeypointId::kLeftElbow, KeypointId::kLeftWrist, 0.12, 0.37, -0.03, 0.53);
  const ArmGestures g = Classify(p);
  EXPECT_NE(g.left_arm, Gesture::kCrossed);
  EXPECT_NE(g.right_arm, Gesture::kCrossed);
}

TEST(GestureTest, HiddenWristLeavesThatArmUndefined) {
  core::Person p = Facing();
  PlaceArm(p, KeypointId::kRightElbow, KeypointId::kRightWrist, -0.28, 0.19, -0.43, 0.20);
  Hide(p, KeypointId::kRightWrist);
  EXPECT_EQ(Classify(p).right_arm, Gesture::kUndefined);
}

TEST(GestureTest, EmptyPersonIsUndefined) {
  const ArmGestures g = Classify(core::Person{});
  EXPECT_EQ(g.left_arm, Gesture::kUndefined);
  EXPECT_EQ(g.right_arm, Gesture::kUndefined);
}

TEST(GestureTest, ConfigRejectsBadValues) {
  GestureConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.min_pointing_extension = 1.5;
  EXPECT_FALSE(config.Validate().ok());
}

TEST(GestureNameTest, NamesEveryGesture) {
  EXPECT_EQ(GestureName(Gesture::kPointingLeft), "pointing_left");
  EXPECT_EQ(GestureName(Gesture::kPointingRight), "pointing_right");
  EXPECT_EQ(GestureName(Gesture::kCall), "call");
  EXPECT_EQ(GestureName(Gesture::kCrossed), "crossed");
  EXPECT_EQ(GestureName(Gesture::kUndefined), "undefined");
}

}  // namespace
}  // namespace pmf::geometry
