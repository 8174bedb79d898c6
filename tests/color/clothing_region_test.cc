#include "pmf/color/clothing_region.h"

#include <cmath>

#include <gtest/gtest.h>

namespace pmf::color {
namespace {

using core::KeypointId;

constexpr float kMinScore = 0.1f;  // reference.md 3.1
constexpr float kTolerancePx = 0.01f;
const cv::Size kImage(/*width=*/640, /*height=*/480);

void Set(core::Person* person, KeypointId id, float x, float y, float score = 0.9f) {
  person->at(id) = {x, y, score};
}

// A frontal person: neck (100, 50), hips at y 200 (the person's left hip on
// the image right), knees at y 300.
core::Person Frontal() {
  core::Person person;
  Set(&person, KeypointId::kNeck, /*x=*/100.0f, /*y=*/50.0f);
  Set(&person, KeypointId::kLeftShoulder, 130.0f, 50.0f);
  Set(&person, KeypointId::kRightShoulder, 70.0f, 50.0f);
  Set(&person, KeypointId::kLeftHip, 130.0f, 200.0f);
  Set(&person, KeypointId::kRightHip, 70.0f, 200.0f);
  return person;
}

void ExpectBox(const std::optional<core::Box>& box, float x, float y, float width, float height) {
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->x, x, kTolerancePx);
  EXPECT_NEAR(box->y, y, kTolerancePx);
  EXPECT_NEAR(box->width, width, kTolerancePx);
  EXPECT_NEAR(box->height, height, kTolerancePx);
}

TEST(ShirtRegionTest, OriginalFormulaWithNeckAndBothHips) {
  // width 60, height 150, centre (100, (2*50 + 200 + 200) / 4 = 125), +- (24, 52.5).
  ExpectBox(ShirtRegion(Frontal(), kImage, kMinScore), /*x=*/76.0f, /*y=*/72.5f,
            /*width=*/48.0f, /*height=*/105.0f);
}

TEST(ShirtRegionTest, HeightFromTheRightHipAsTheOriginal) {
  core::Person person = Frontal();
  Set(&person, KeypointId::kRightHip, 70.0f, 210.0f);
  Set(&person, KeypointId::kLeftHip, 130.0f, 190.0f);
  // height |50 - 210| = 160 -> +- 56; centre y (100 + 210 + 190) / 4 = 125.
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 76.0f, 69.0f, 48.0f, 112.0f);
}

TEST(ShirtRegionTest, NeckFromTheShouldersWhenNotGiven) {
  core::Person person = Frontal();
  person.at(KeypointId::kNeck).score = 0.0f;
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 76.0f, 72.5f, 48.0f, 105.0f);
}

TEST(ShirtRegionTest, SidewaysPersonKeepsAMinimumWidth) {
  core::Person person = Frontal();
  Set(&person, KeypointId::kLeftHip, 102.0f, 200.0f);
  Set(&person, KeypointId::kRightHip, 98.0f, 200.0f);
  // span 4 < 0.33 * 150 = 49.5 -> half width 0.4 * 49.5 = 19.8.
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 80.2f, 72.5f, 39.6f, 105.0f);
}

TEST(ShirtRegionTest, OneHipScaledFromTheShoulders) {
  core::Person person = Frontal();
  person.at(KeypointId::kRightHip).score = 0.05f;  // below the threshold
  // hip span 0.737 * 60 = 44.247 -> half width 17.699; centre x (100 + 130) / 2.
  const float half_width = 0.4f * 60.0f * 0.191f / 0.259f;
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 115.0f - half_width, 72.5f, 2.0f * half_width,
            105.0f);
}

TEST(ShirtRegionTest, OneHipAndNoShouldersScaledFromTheTorso) {
  core::Person person = Frontal();
  person.at(KeypointId::kRightHip).score = 0.0f;
  person.at(KeypointId::kLeftShoulder).score = 0.0f;
  // hip span 0.663 * 150 = 99.48 -> half width 39.79.
  const float half_width = 0.4f * 150.0f * 0.191f / 0.288f;
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 115.0f - half_width, 72.5f, 2.0f * half_width,
            105.0f);
}

TEST(ShirtRegionTest, UpperBodyOnlyFromTheShoulders) {
  core::Person person = Frontal();
  person.at(KeypointId::kLeftHip).score = 0.0f;
  person.at(KeypointId::kRightHip).score = 0.0f;
  // torso 1.112 * 60 = 66.72 below the neck, hip span 44.25.
  const float torso = 60.0f * 0.288f / 0.259f;
  const float half_width = 0.4f * 60.0f * 0.191f / 0.259f;
  const float centre_y = (2.0f * 50.0f + 2.0f * (50.0f + torso)) / 4.0f;
  ExpectBox(ShirtRegion(person, kImage, kMinScore), 100.0f - half_width, centre_y - 0.35f * torso,
            2.0f * half_width, 0.7f * torso);
}

TEST(ShirtRegionTest, NothingWithoutNeckOrShoulders) {
  core::Person person = Frontal();
  person.at(KeypointId::kNeck).score = 0.0f;
  person.at(KeypointId::kLeftShoulder).score = 0.0f;
  EXPECT_FALSE(ShirtRegion(person, kImage, kMinScore).has_value());
  EXPECT_FALSE(ShirtRegion(core::Person{}, kImage, kMinScore).has_value());
  // Neck alone: no hips and no shoulder span to scale from.
  core::Person neck_only;
  Set(&neck_only, KeypointId::kNeck, 100.0f, 50.0f);
  EXPECT_FALSE(ShirtRegion(neck_only, kImage, kMinScore).has_value());
}

TEST(ShirtRegionTest, ScoreMustBeAboveTheThreshold) {
  core::Person person = Frontal();
  for (auto& keypoint : person.keypoints) keypoint.score = kMinScore;  // not > 0.1
  EXPECT_FALSE(ShirtRegion(person, kImage, kMinScore).has_value());
}

TEST(ShirtRegionTest, ClippedToTheImageAndDroppedWhenTiny) {
  // Box x 76..124: a 90 px wide image keeps 76..90.
  ExpectBox(ShirtRegion(Frontal(), {/*width=*/90, /*height=*/480}, kMinScore), 76.0f, 72.5f, 14.0f,
            105.0f);
  // 78 px wide leaves 2 px < kMinRegionSidePx.
  EXPECT_FALSE(ShirtRegion(Frontal(), {78, 480}, kMinScore).has_value());
  EXPECT_FALSE(ShirtRegion(Frontal(), {0, 0}, kMinScore).has_value());
}

core::Person WithKnees(core::Person person) {
  Set(&person, KeypointId::kLeftKnee, 132.0f, 300.0f, /*score=*/0.8f);
  Set(&person, KeypointId::kRightKnee, 68.0f, 300.0f, /*score=*/0.9f);
  person.at(KeypointId::kRightHip).score = 0.6f;
  return person;
}

TEST(TrouserRegionTest, SquareAtMidThighScaledWithTheThigh) {
  core::Person person = WithKnees(Frontal());
  person.at(KeypointId::kRightKnee).score = 0.0f;  // left leg only
  // Left thigh (130, 200) -> (132, 300): length 100.02, mid (131, 250), side 25.005.
  const float side = 0.25f * std::hypot(2.0f, 100.0f);
  ExpectBox(TrouserRegion(person, kImage, kMinScore), 131.0f - side / 2, 250.0f - side / 2, side,
            side);
}

TEST(TrouserRegionTest, LegsApartUseTheMoreConfidentLegNotTheGap) {
  // Left leg min score 0.8, right 0.6; patches x 118.5..143.5 and 56.5..81.5 do not touch.
  const std::optional<core::Box> box = TrouserRegion(WithKnees(Frontal()), kImage, kMinScore);
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->x + box->width / 2, 131.0f, kTolerancePx);
  EXPECT_NEAR(box->width, 0.25f * std::hypot(2.0f, 100.0f), kTolerancePx);
}

TEST(TrouserRegionTest, LegsTogetherUseBoth) {
  core::Person person;
  Set(&person, KeypointId::kLeftHip, 105.0f, 200.0f);
  Set(&person, KeypointId::kLeftKnee, 104.0f, 300.0f);
  Set(&person, KeypointId::kRightHip, 95.0f, 200.0f);
  Set(&person, KeypointId::kRightKnee, 96.0f, 300.0f);
  // Mid-thighs (104.5, 250) and (95.5, 250), side 25.005: union x 83.0 .. 117.0.
  const float half = 0.25f * std::hypot(1.0f, 100.0f) / 2.0f;
  ExpectBox(TrouserRegion(person, kImage, kMinScore), 95.5f - half, 250.0f - half,
            9.0f + 2.0f * half, 2.0f * half);
}

TEST(TrouserRegionTest, TwiceTheSizeTwiceThePatch) {
  core::Person small = WithKnees(Frontal());
  core::Person large = small;
  for (auto& keypoint : large.keypoints) {
    keypoint.x *= 2.0f;
    keypoint.y *= 2.0f;
  }
  const auto small_box = TrouserRegion(small, {2000, 2000}, kMinScore);
  const auto large_box = TrouserRegion(large, {2000, 2000}, kMinScore);
  ASSERT_TRUE(small_box && large_box);
  EXPECT_NEAR(large_box->width, 2.0f * small_box->width, kTolerancePx);
  EXPECT_NEAR(large_box->height, 2.0f * small_box->height, kTolerancePx);
}

TEST(TrouserRegionTest, KneesUnseenPatchJustBelowTheHips) {
  // Thigh 0.851 * torso 150 = 127.6, straight down from the left hip (ties: left).
  const float thigh = 150.0f * 0.245f / 0.288f;
  const float side = 0.25f * thigh;
  ExpectBox(TrouserRegion(Frontal(), kImage, kMinScore), 130.0f - side / 2,
            200.0f + thigh / 2 - side / 2, side, side);
  // Without the neck or shoulders, from the hip span: 1.283 * 60.
  core::Person hips_only = Frontal();
  for (const KeypointId id :
       {KeypointId::kNeck, KeypointId::kLeftShoulder, KeypointId::kRightShoulder}) {
    hips_only.at(id).score = 0.0f;
  }
  const float thigh_from_hips = 60.0f * 0.245f / 0.191f;
  const auto box = TrouserRegion(hips_only, kImage, kMinScore);
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->width, 0.25f * thigh_from_hips, kTolerancePx);
  EXPECT_NEAR(box->y + box->height / 2, 200.0f + thigh_from_hips / 2, kTolerancePx);
}

TEST(TrouserRegionTest, NothingWithoutHips) {
  core::Person person = WithKnees(Frontal());
  person.at(KeypointId::kLeftHip).score = 0.0f;
  person.at(KeypointId::kRightHip).score = 0.0f;
  EXPECT_FALSE(TrouserRegion(person, kImage, kMinScore).has_value());
  // One hip, no neck, no knee: nothing to scale the thigh by.
  core::Person one_hip;
  Set(&one_hip, KeypointId::kLeftHip, 130.0f, 200.0f);
  EXPECT_FALSE(TrouserRegion(one_hip, kImage, kMinScore).has_value());
}

TEST(TrouserRegionTest, PatchBelowTheImageIsDropped) {
  // Hips at the bottom edge, knees unseen: the patch would start at y 200 + 48.
  EXPECT_FALSE(TrouserRegion(Frontal(), {640, 201}, kMinScore).has_value());
}

TEST(ClothingRegionTest, NanKeypointsGiveNoRegion) {
  core::Person person = WithKnees(Frontal());
  for (auto& keypoint : person.keypoints) keypoint.x = std::nanf("");
  EXPECT_FALSE(ShirtRegion(person, kImage, kMinScore).has_value());
  EXPECT_FALSE(TrouserRegion(person, kImage, kMinScore).has_value());
}

TEST(PixelRectTest, RoundsOutwardAndClips) {
  EXPECT_EQ(PixelRect({/*x=*/10.2f, /*y=*/20.7f, /*width=*/5.1f, /*height=*/3.0f}, kImage),
            cv::Rect(10, 20, 6, 4));
  EXPECT_EQ(PixelRect({-5.0f, 470.0f, 20.0f, 20.0f}, kImage), cv::Rect(0, 470, 15, 10));
  EXPECT_TRUE(PixelRect({700.0f, 10.0f, 5.0f, 5.0f}, kImage).empty());
  EXPECT_TRUE(PixelRect({std::nanf(""), 10.0f, 5.0f, 5.0f}, kImage).empty());
  EXPECT_TRUE(PixelRect({1e30f, 10.0f, 5.0f, 5.0f}, kImage).empty());
}

}  // namespace
}  // namespace pmf::color
