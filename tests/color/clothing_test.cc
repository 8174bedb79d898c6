#include "pmf/color/clothing.h"

#include <gtest/gtest.h>

#include "synthetic_patch.h"

namespace pmf::color {
namespace {

using core::KeypointId;

void Set(core::Person* person, KeypointId id, float x, float y) { person->at(id) = {x, y, 0.9f}; }

// A 240 x 400 scene: gray-green background, a red shirt from y 40 to 210 and
// blue trousers from y 200 down, between x 60 and 180.
struct Scene {
  cv::Mat bgr;
  core::Person person;
};

Scene MakeScene() {
  Scene scene;
  scene.bgr = testing::FlatPatch({110, 130, 110}, {/*width=*/240, /*height=*/400}, 0.0);
  scene.bgr(cv::Rect(60, 40, 120, 170)).setTo(cv::Scalar(/*b=*/35, /*g=*/25, /*r=*/190));
  scene.bgr(cv::Rect(60, 200, 120, 200)).setTo(cv::Scalar(120, 60, 20));
  Set(&scene.person, KeypointId::kLeftShoulder, /*x=*/160.0f, /*y=*/50.0f);
  Set(&scene.person, KeypointId::kRightShoulder, 80.0f, 50.0f);
  Set(&scene.person, KeypointId::kNeck, 120.0f, 50.0f);
  Set(&scene.person, KeypointId::kLeftHip, 145.0f, 200.0f);
  Set(&scene.person, KeypointId::kRightHip, 95.0f, 200.0f);
  Set(&scene.person, KeypointId::kLeftKnee, 146.0f, 300.0f);
  Set(&scene.person, KeypointId::kRightKnee, 94.0f, 300.0f);
  return scene;
}

TEST(AnalyzeTest, RedShirtBlueTrousers) {
  const Scene scene = MakeScene();
  const auto shirt = AnalyzeShirt(scene.bgr, scene.person, ColorConfig{});
  ASSERT_TRUE(shirt.ok()) << shirt.status();
  ASSERT_TRUE(shirt->has_value());
  ASSERT_FALSE((*shirt)->colors.empty());
  EXPECT_EQ((*shirt)->colors.front().family, ColorFamily::kRed);
  EXPECT_NEAR((*shirt)->colors.front().fraction, 1.0f, 1e-6);
  const auto region = ShirtRegion(scene.person, scene.bgr.size(), ColorConfig{}.min_keypoint_score);
  ASSERT_TRUE(region.has_value());
  EXPECT_EQ((*shirt)->roi.x, region->x);
  EXPECT_EQ((*shirt)->roi.height, region->height);

  const auto trousers = AnalyzeTrousers(scene.bgr, scene.person, ColorConfig{});
  ASSERT_TRUE(trousers.ok()) << trousers.status();
  ASSERT_TRUE(trousers->has_value());
  EXPECT_EQ((*trousers)->colors.front().family, ColorFamily::kBlue);
  EXPECT_NEAR((*trousers)->colors.front().fraction, 1.0f, 1e-6);
}

TEST(AnalyzeTest, NoRegionIsNulloptNotAnError) {
  const Scene scene = MakeScene();
  const auto shirt = AnalyzeShirt(scene.bgr, core::Person{}, ColorConfig{});
  ASSERT_TRUE(shirt.ok()) << shirt.status();
  EXPECT_FALSE(shirt->has_value());
  const auto trousers = AnalyzeTrousers(scene.bgr, core::Person{}, ColorConfig{});
  ASSERT_TRUE(trousers.ok()) << trousers.status();
  EXPECT_FALSE(trousers->has_value());
  // A person entirely outside the image.
  core::Person outside = scene.person;
  for (auto& keypoint : outside.keypoints) keypoint.x += 1000.0f;
  const auto far = AnalyzeShirt(scene.bgr, outside, ColorConfig{});
  ASSERT_TRUE(far.ok()) << far.status();
  EXPECT_FALSE(far->has_value());
}

TEST(AnalyzeTest, BadImageOrConfigIsInvalidArgument) {
  const Scene scene = MakeScene();
  cv::Mat gray;
  cv::extractChannel(scene.bgr, gray, 0);
  EXPECT_EQ(AnalyzeShirt(gray, scene.person, ColorConfig{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(AnalyzeTrousers(cv::Mat(), core::Person{}, ColorConfig{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  ColorConfig bad;
  bad.max_samples = 0;
  EXPECT_EQ(AnalyzeShirt(scene.bgr, scene.person, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::color
