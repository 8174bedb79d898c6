#include <gtest/gtest.h>

#include "pmf/pose/far_people.h"

namespace pmf::pose {
namespace {

TEST(FarPeopleConfigTest, DefaultIsValid) { EXPECT_TRUE(FarPeopleConfig{}.Validate().ok()); }

TEST(FarPeopleConfigTest, BadValuesAreRefused) {
  auto refused = [](auto change) {
    FarPeopleConfig config;
    change(config);
    return config.Validate().code() == absl::StatusCode::kInvalidArgument;
  };
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.tiles = -1; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.tiles = 9; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.band_top = 0.7f; }));  // above the bottom
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.band_bottom = 1.5f; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.band_top = -0.1f; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.min_person_score = 2.0f; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.same_person_overlap = -1.0f; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.edge_margin_px = -1; }));
  EXPECT_TRUE(refused([](FarPeopleConfig& c) { c.part_of_fraction = 0.0f; }));
}

TEST(FarPeopleTilesTest, TwoTilesCoverTheBandOfAFourThreeFrame) {
  FarPeopleConfig config;
  config.tiles = 2;
  config.band_top = 0.15f;
  config.band_bottom = 0.75f;
  const auto tiles = FarPeopleTiles({768, 576}, {256, 192}, config);
  ASSERT_EQ(tiles.size(), 2u);
  // Band rows 86..432; a tile as wide as the band is tall times 4:3.
  for (const cv::Rect& tile : tiles) {
    EXPECT_EQ(tile.y, 86);
    EXPECT_EQ(tile.height, 346);
    EXPECT_EQ(tile.width, 461);
  }
  EXPECT_EQ(tiles.front().x, 0);
  EXPECT_EQ(tiles.back().br().x, 768);
}

TEST(FarPeopleTilesTest, ManyTilesAreAtLeastAShareOfTheWidthAndNoneIsOutside) {
  FarPeopleConfig config;
  config.tiles = 3;
  config.band_top = 0.3f;
  config.band_bottom = 0.5f;
  const auto tiles = FarPeopleTiles({640, 480}, {256, 192}, config);
  ASSERT_EQ(tiles.size(), 3u);
  for (const cv::Rect& tile : tiles) {
    EXPECT_GE(tile.width, 214);  // ceil(640 / 3)
    EXPECT_EQ(tile & cv::Rect(0, 0, 640, 480), tile);
  }
  EXPECT_EQ(tiles.back().br().x, 640);
}

TEST(FarPeopleTilesTest, OffOrTooSmallGivesNoTile) {
  FarPeopleConfig config;
  config.tiles = 0;
  EXPECT_TRUE(FarPeopleTiles({640, 480}, {256, 192}, config).empty());
  config.tiles = 2;
  EXPECT_TRUE(FarPeopleTiles({40, 30}, {256, 192}, config).empty());
  // A band wider than the frame once scaled: one tile, the whole width.
  config.band_top = 0.0f;
  config.band_bottom = 1.0f;
  EXPECT_EQ(FarPeopleTiles({640, 480}, {256, 192}, config).size(), 1u);
}

TEST(FarPeopleTilesTest, OneTileSitsInTheMiddle) {
  FarPeopleConfig config;
  config.tiles = 1;
  config.band_top = 0.25f;
  config.band_bottom = 0.75f;
  const auto tiles = FarPeopleTiles({640, 480}, {256, 192}, config);
  ASSERT_EQ(tiles.size(), 1u);
  EXPECT_EQ(tiles[0], cv::Rect(0, 120, 640, 240));  // 240 x 4/3 = 320 < a 1/1 share: 640
  config.tiles = 2;
  const auto two = FarPeopleTiles({640, 480}, {256, 192}, config);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], cv::Rect(0, 120, 320, 240));
  EXPECT_EQ(two[1], cv::Rect(320, 120, 320, 240));
}

TEST(ShareInsideTest, PiecesOfAPersonLieInsideHim) {
  const core::Box person{100, 100, 30, 90};
  // Head and shoulders of him.
  EXPECT_DOUBLE_EQ(ShareInside({105, 100, 20, 30}, person), 1.0);
  // Half of a neighbour's box overlaps him.
  EXPECT_DOUBLE_EQ(ShareInside({115, 100, 30, 90}, person), 0.5);
  EXPECT_DOUBLE_EQ(ShareInside({200, 100, 30, 90}, person), 0.0);
  EXPECT_DOUBLE_EQ(ShareInside({100, 100, 0, 90}, person), 0.0);
}

TEST(SamePersonTest, OverlapOrMutualCentres) {
  const core::Box person{100, 100, 30, 90};
  EXPECT_TRUE(SamePerson(person, {102, 104, 30, 86}, 0.3));
  // A box of the legs only: low overlap, but each holds the other's centre.
  EXPECT_TRUE(SamePerson(person, {105, 130, 20, 55}, 0.9));
  // A neighbour beside him.
  EXPECT_FALSE(SamePerson(person, {128, 100, 30, 90}, 0.3));
}

}  // namespace
}  // namespace pmf::pose
