#include "pmf/color/skin.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "pmf/color/dominant_colors.h"

namespace pmf::color {
namespace {

TEST(SkinTest, SkinTonesLookLikeSkin) {
  // Light to dark skin tones (RGB), as sampled from the face-api photos.
  for (const cv::Vec3b& rgb :
       {cv::Vec3b(233, 190, 170), cv::Vec3b(214, 160, 130), cv::Vec3b(190, 130, 100),
        cv::Vec3b(150, 95, 70), cv::Vec3b(105, 65, 50)}) {
    EXPECT_TRUE(LooksLikeSkin(rgb)) << rgb;
  }
}

TEST(SkinTest, GarmentColoursDoNotLookLikeSkin) {
  for (const cv::Vec3b& rgb :
       {cv::Vec3b(200, 30, 30), cv::Vec3b(230, 90, 60), cv::Vec3b(20, 30, 90),
        cv::Vec3b(30, 30, 30), cv::Vec3b(128, 128, 128), cv::Vec3b(240, 240, 240),
        cv::Vec3b(60, 120, 60), cv::Vec3b(120, 60, 140)}) {
    EXPECT_FALSE(LooksLikeSkin(rgb)) << rgb;
  }
}

// A region, as BGR, filled left to right with the given RGB colours in the
// given shares.
cv::Mat Stripes(const std::vector<std::pair<cv::Vec3b, int>>& columns) {
  int width = 0;
  for (const auto& [rgb, w] : columns) width += w;
  cv::Mat image(40, width, CV_8UC3);
  int x = 0;
  for (const auto& [rgb, w] : columns) {
    image(cv::Rect(x, 0, w, 40)).setTo(cv::Scalar(rgb[2], rgb[1], rgb[0]));
    x += w;
  }
  return image;
}

TEST(SkinTest, ALowNecklineDoesNotNameTheShirt) {
  // 55 % skin, 45 % red top: the shirt is red.
  const cv::Mat region = Stripes({{cv::Vec3b(214, 160, 130), 55}, {cv::Vec3b(200, 30, 30), 45}});
  const auto colors = DominantColors(region, cv::Rect(0, 0, region.cols, region.rows), {});
  ASSERT_TRUE(colors.ok()) << colors.status();
  ASSERT_FALSE(colors->empty());
  EXPECT_EQ(colors->front().family, ColorFamily::kRed) << colors->front().name;
  EXPECT_NEAR(colors->front().fraction, 1.0f, 1e-6);
}

TEST(SkinTest, AShirtThatIsAllSkinToneKeepsItsColour) {
  // A beige shirt is inside the skin box: with nothing else left, it stays.
  const cv::Mat region = Stripes({{cv::Vec3b(225, 190, 160), 90}, {cv::Vec3b(30, 30, 30), 10}});
  const auto colors = DominantColors(region, cv::Rect(0, 0, region.cols, region.rows), {});
  ASSERT_TRUE(colors.ok()) << colors.status();
  EXPECT_TRUE(LooksLikeSkin(colors->front().rgb)) << colors->front().name;
  EXPECT_NEAR(colors->front().fraction, 0.9f, 0.02);
}

TEST(SkinTest, ExclusionCanBeTurnedOff) {
  const cv::Mat region = Stripes({{cv::Vec3b(214, 160, 130), 55}, {cv::Vec3b(200, 30, 30), 45}});
  ColorConfig config;
  config.exclude_skin = false;
  const auto colors = DominantColors(region, cv::Rect(0, 0, region.cols, region.rows), config);
  ASSERT_TRUE(colors.ok());
  EXPECT_NEAR(colors->front().fraction, 0.55f, 0.02);
}

}  // namespace
}  // namespace pmf::color
