// Comparing clothing colours (target_id/clothing_signature.h) and fusing
// them with the SIFT score (identifier.h).
#include "pmf/target_id/clothing_signature.h"

#include <gtest/gtest.h>

#include "pmf/color/color_space.h"
#include "pmf/target_id/identifier.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

const cv::Vec3b kRed(200, 30, 30), kNavy(20, 30, 90), kBlack(20, 20, 20);

cv::Vec3f LabOf(const cv::Vec3b& rgb) {
  const color::Lab lab = color::RgbToLab(rgb);
  return {lab.l, lab.a, lab.b};
}

std::vector<ColourCluster> Set(std::initializer_list<std::pair<cv::Vec3b, float>> colours) {
  std::vector<ColourCluster> set;
  for (const auto& [rgb, fraction] : colours) set.push_back({LabOf(rgb), fraction});
  return set;
}

TEST(ClothingSignatureTest, SameColoursAreNearOthersFar) {
  const auto red_coat = Set({{kRed, 0.6f}, {kNavy, 0.4f}});
  EXPECT_NEAR(*ColourDistance(red_coat, red_coat), 0.0, 1e-6);
  // Same colours in other shares: only the moved share costs.
  const auto more_navy = Set({{kRed, 0.4f}, {kNavy, 0.6f}});
  const double moved = 0.2 * cv::norm(LabOf(kRed) - LabOf(kNavy));
  EXPECT_NEAR(*ColourDistance(red_coat, more_navy), moved, 1e-3);
  EXPECT_GT(*ColourDistance(red_coat, Set({{kBlack, 1.0f}})), 30.0);
  EXPECT_FALSE(ColourDistance(red_coat, {}).has_value());
}

TEST(ClothingSignatureTest, BothGarmentsMustMatch) {
  ClothingSignature model{Set({{kRed, 1.0f}}), Set({{kNavy, 1.0f}})};
  ClothingSignature same_shirt_black_trousers{Set({{kRed, 1.0f}}), Set({{kBlack, 1.0f}})};
  EXPECT_NEAR(*ClothingDistance(model, model), 0.0, 1e-6);
  EXPECT_NEAR(*ClothingDistance(model, same_shirt_black_trousers),
              cv::norm(LabOf(kNavy) - LabOf(kBlack)), 1e-3);
  ClothingSignature shirt_only{Set({{kRed, 1.0f}}), {}};
  EXPECT_NEAR(*ClothingDistance(model, shirt_only), 0.0, 1e-6);  // trousers not seen
  EXPECT_FALSE(ClothingDistance(model, ClothingSignature{}).has_value());
}

TEST(ClothingSignatureTest, PoolingKeepsARegularSample) {
  ClothingSignature pooled;
  for (int frame = 0; frame < 100; ++frame) {
    PoolSignature({Set({{kRed, 1.0f}}), {}}, /*max_clusters=*/16, &pooled);
    EXPECT_LE(pooled.shirt.size(), 16u);
  }
  EXPECT_GE(pooled.shirt.size(), 8u);
  EXPECT_TRUE(pooled.trousers.empty());
}

// The synthetic target seen in its own turn: found by SIFT alone, refused
// when its clothes are another colour, and the fused score is the SIFT score
// plus the colour evidence.
TEST(ClothingFusionTest, VetoAndBonus) {
  auto model_ptr = synthetic::SmallModel(/*seed=*/1);
  ASSERT_NE(model_ptr, nullptr);
  AppearanceModel dressed = *model_ptr;
  dressed.set_clothing({Set({{kRed, 1.0f}}), Set({{kNavy, 1.0f}})});
  auto model = std::make_shared<const AppearanceModel>(dressed);
  const std::vector<TurnFrame> turn = synthetic::PatternTurn(/*seed=*/1);
  const TurnFrame& front = turn[0];
  const IdentifierConfig config;

  Identifier sift_only(model, config);
  auto plain =
      sift_only.Identify(front.bgr, front.depth_m, std::vector<Candidate>{{front.box, 1.0}});
  ASSERT_TRUE(plain.ok()) << plain.status();
  ASSERT_EQ(plain->target, 0);
  EXPECT_EQ(plain->scores[0].score, plain->scores[0].sift_score);
  EXPECT_FALSE(plain->scores[0].clothing_distance.has_value());

  Identifier same(model, config);
  auto dressed_alike = same.Identify(
      front.bgr, front.depth_m,
      std::vector<Candidate>{{front.box, 1.0, {Set({{kRed, 1.0f}}), Set({{kNavy, 1.0f}})}}});
  ASSERT_TRUE(dressed_alike.ok());
  EXPECT_NEAR(dressed_alike->scores[0].score,
              dressed_alike->scores[0].sift_score + config.colour_weight, 1e-9);

  Identifier other(model, config);
  auto other_clothes = other.Identify(
      front.bgr, front.depth_m,
      std::vector<Candidate>{{front.box, 1.0, {Set({{kBlack, 1.0f}}), Set({{kBlack, 1.0f}})}}});
  ASSERT_TRUE(other_clothes.ok());
  EXPECT_GT(other_clothes->scores[0].sift_score, 1.0);
  EXPECT_EQ(other_clothes->scores[0].score, 0.0);
  EXPECT_EQ(other_clothes->target, -1);
}

TEST(ClothingFusionTest, ColourAloneIsNoTarget) {
  IdentifierConfig config;
  config.colour_weight = 1.0;
  EXPECT_FALSE(config.Validate().ok());
  config.colour_weight = 0.7;
  config.colour_veto_de = 0.0;
  EXPECT_FALSE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::target_id
