// People the pose stages find on vtest.avi (tools/labels/vtest_people.txt,
// every clearly visible person of 24 frames, split A/B by time before any
// tuning): issue 21's bar on the held-out half, and what the far-people tiles
// add over the whole-frame pass alone. Scored as pmf-eval-people scores
// (tools/people_found.h).
#include <gtest/gtest.h>

#include <cstdio>

#include "people_found.h"
#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

std::array<eval::PeopleTally, 2> Evaluate(const PipelineConfig& config) {
  auto pipeline = Pipeline::Create(config);
  EXPECT_TRUE(pipeline.ok()) << pipeline.status();
  if (!pipeline.ok()) return {};
  const auto labels = eval::ReadPeopleLabels(PMF_PEOPLE_FOUND_LABELS);
  EXPECT_EQ(labels.size(), 24u);
  const auto halves = eval::EvaluatePeopleFound(
      **pipeline, (core::DataDir() / "opencv" / "vtest.avi").string(), labels, 1);
  EXPECT_TRUE(halves.ok()) << halves.status();
  return halves.ok() ? *halves : std::array<eval::PeopleTally, 2>{};
}

TEST(PeopleFoundTest, HeldOutHalfMeetsTheBarWithTheDefaults) {
  const auto halves = Evaluate(PipelineConfig{});
  std::printf("%s\n%s\n", eval::FormatPeopleTally("half A (tuning)", halves[0]).c_str(),
              eval::FormatPeopleTally("half B (held out)", halves[1]).c_str());
  const eval::PeopleTally& held_out = halves[1];
  EXPECT_EQ(held_out.frames, 12);
  EXPECT_GE(held_out.labelled, 60);
  // Issue 21: >= 90 % of the clearly visible people, <= 5 % false people.
  EXPECT_GE(held_out.Recall(), 0.90);
  EXPECT_LE(held_out.FalseShare(), 0.05);
}

TEST(PeopleFoundTest, TilesFindPeopleTheWholeFrameMisses) {
  PipelineConfig without;
  without.far_people.tiles = 0;
  const auto before = Evaluate(without);
  const auto after = Evaluate(PipelineConfig{});
  for (int h = 0; h < 2; ++h) {
    std::printf("half %c: recall %d/%d without the tiles, %d/%d with them\n", 'A' + h,
                before[h].matched, before[h].labelled, after[h].matched, after[h].labelled);
    // At least 5 more of the ~68 people of each half (measured: 14 on A).
    EXPECT_GE(after[h].matched, before[h].matched + 5);
  }
}

}  // namespace
}  // namespace pmf::pipeline
