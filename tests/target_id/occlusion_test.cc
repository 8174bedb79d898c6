// Paper 000 Fig. 17 on real clothing: the target stands at 1.5 m facing the
// camera; another person (a plain dark coat) at 0.8 m slides in from the
// left and covers 0 to 100 % of the target's box. Depth removes the
// occluder from the target's foreground, so matches can only fall. Prints
// inliers and score per occluded fraction for every appearance.
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "photo_fixtures.h"
#include "pmf/target_id/identifier.h"

namespace pmf::target_id {
namespace {

constexpr double kTargetDistanceM = 1.5;  // paper: X1 = 1500 mm
constexpr int kSteps = 10;                // 10 % of the box per step
// Every appearance is still accepted with this much of its box covered
// (measured: the first rejection came at 50-70 % depending on the print;
// see the printed table).
constexpr double kAcceptedUpTo = 0.4;

struct Step {
  double fraction = 0.0;
  int inliers = 0;
  double score = 0.0;
};

std::vector<Step> SlideOccluder(const synthetic::Appearance& appearance,
                                const std::shared_ptr<const AppearanceModel>& model) {
  // Each step searched afresh (no memory), as the paper's per-position matches.
  Identifier identifier(model, IdentifierConfig{.use_memory = false});
  std::vector<Step> steps;
  for (int k = 0; k <= kSteps; ++k) {
    synthetic::View view;
    view.angle_deg = 2.5;
    view.distance_m = kTargetDistanceM;
    view.effects = {/*noise_sigma=*/4.0, /*gain=*/1.0, /*offset=*/0.0, /*seed=*/7};
    view.occluded_fraction = static_cast<double>(k) / kSteps;
    const synthetic::SyntheticFrame f = synthetic::Render(appearance, synthetic::TestWall(), view);
    const std::vector<Candidate> one = {{f.box, kTargetDistanceM}};
    auto result = identifier.Identify(f.bgr, f.depth_m, one);
    EXPECT_TRUE(result.ok()) << result.status();
    if (!result.ok()) break;
    steps.push_back({view.occluded_fraction, result->scores[0].inliers, result->scores[0].score});
  }
  return steps;
}

void Print(const synthetic::Appearance& appearance, const std::vector<Step>& steps) {
  std::printf("occlusion %-9s covered:", appearance.name.c_str());
  for (const Step& s : steps) std::printf(" %4.0f%%", 100.0 * s.fraction);
  std::printf("\n%-19s inliers:", "");
  for (const Step& s : steps) std::printf(" %5d", s.inliers);
  std::printf("\n%-19s   score:", "");
  for (const Step& s : steps) std::printf(" %5.2f", s.score);
  std::printf("\n");
}

TEST(OcclusionTest, MatchesFallAsTheOccluderCoversTheTarget) {
  const auto& appearances = synthetic::Appearances();
  ASSERT_GE(appearances.size(), 4u);
  for (const synthetic::Appearance& appearance : appearances) {
    const auto model = synthetic::BuildModel(appearance);
    ASSERT_NE(model, nullptr);
    const std::vector<Step> steps = SlideOccluder(appearance, model);
    ASSERT_EQ(steps.size(), static_cast<std::size_t>(kSteps + 1));
    Print(appearance, steps);
    const int unoccluded = steps.front().inliers;
    // Monotone-ish: a step may regain a little (RANSAC, features at the
    // occluder's edge) but not more than 10 % of the unoccluded matches + 3.
    int lowest = unoccluded;
    for (const Step& s : steps) {
      EXPECT_LE(s.inliers, lowest + unoccluded / 10 + 3)
          << appearance.name << " at " << s.fraction * 100 << " %";
      lowest = std::min(lowest, s.inliers);
      if (s.fraction <= kAcceptedUpTo + 1e-9) {
        EXPECT_GE(s.score, 1.0) << appearance.name << " at " << s.fraction * 100 << " %";
      }
    }
    EXPECT_LT(steps[kSteps / 2].inliers, unoccluded) << appearance.name;
    EXPECT_LT(steps.back().score, 1.0) << appearance.name << " hidden entirely";
    EXPECT_EQ(steps.back().inliers, 0) << appearance.name << " hidden entirely";
  }
}

}  // namespace
}  // namespace pmf::target_id
