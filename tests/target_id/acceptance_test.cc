// Paper 000 Table 1 on real clothing: each appearance model (made from a
// synthetic turn at 1 m) against each person's test turn at 1.0, 1.5, 2.0
// and 2.5 m (36 frames every 10 degrees, starting at 2.5 so no frame is a
// model frame; another wall behind; Gaussian noise sigma 4 and a brightness
// gain 0.7-1.3 and offset +-15 per frame, fixed seeds). An entry is the
// fraction of frames accepted (score >= 1), as in the paper.
//
// Asserted: the right model accepts >= 90 % of the frames where the print
// faces the camera (|angle| <= 60 deg); it claims <= 5 % of the back views
// (blurred: no print to see); a wrong model accepts <= 5 % of all frames.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "photo_fixtures.h"
#include "pmf/target_id/identifier.h"

namespace pmf::target_id {
namespace {

using synthetic::SyntheticFrame;

constexpr int kTestFrames = 36;           // every 10 degrees
constexpr double kFirstAngleDeg = 2.5;    // between the turn's 5-degree frames
constexpr double kNoiseSigma = 4.0;       // [grey levels]
constexpr double kMinRightVisible = 0.9;  // brief: right model, print visible
constexpr double kMaxWrong = 0.05;        // brief: wrong model, any frame
constexpr double kMaxRightBack = 0.05;    // nothing to recognise on the back

struct Cell {
  int frames = 0, accepted = 0;
  int visible = 0, visible_accepted = 0;  // |angle| <= 60 deg
  int back = 0, back_accepted = 0;        // |angle - 180| <= 60 deg
  double best_score = 0.0;
};

Cell Run(const std::shared_ptr<const AppearanceModel>& model,
         const std::vector<SyntheticFrame>& sequence) {
  Identifier identifier(model);  // with memory: the frames are a continuous turn
  Cell cell;
  for (const SyntheticFrame& f : sequence) {
    const std::vector<Candidate> one = {{f.box, f.view.distance_m}};
    auto result = identifier.Identify(f.bgr, f.depth_m, one);
    EXPECT_TRUE(result.ok()) << result.status();
    if (!result.ok()) continue;
    const bool accepted = result->target == 0;
    ++cell.frames;
    cell.accepted += accepted;
    cell.best_score = std::max(cell.best_score, result->scores[0].score);
    if (synthetic::PatternVisible(f.view.angle_deg)) {
      ++cell.visible;
      cell.visible_accepted += accepted;
    }
    if (synthetic::PatternVisible(f.view.angle_deg - 180.0)) {
      ++cell.back;
      cell.back_accepted += accepted;
    }
  }
  return cell;
}

void Print(double distance_m, const std::vector<synthetic::Appearance>& appearances,
           const std::vector<std::vector<Cell>>& cells) {
  std::printf(
      "Table 1 at %.1f m: fraction of %d test frames accepted (rows: models made at 1 m; "
      "columns: test turns)\n  diagonal: all / print visible (|a| <= 60 deg) / back "
      "(|a - 180| <= 60 deg); [best wrong score]\n%-10s",
      distance_m, kTestFrames, "model");
  for (const auto& a : appearances) std::printf("%16s", a.name.c_str());
  std::printf("\n");
  for (std::size_t m = 0; m < cells.size(); ++m) {
    std::printf("%-10s", appearances[m].name.c_str());
    double best_wrong = 0.0;
    for (std::size_t s = 0; s < cells[m].size(); ++s) {
      const Cell& c = cells[m][s];
      const double all = synthetic::Fraction(c.accepted, c.frames);
      if (m == s) {
        std::printf("  %.2f/%.2f/%.2f", all, synthetic::Fraction(c.visible_accepted, c.visible),
                    synthetic::Fraction(c.back_accepted, c.back));
      } else {
        std::printf("%16.2f", all);
        best_wrong = std::max(best_wrong, c.best_score);
      }
    }
    std::printf("  [%.2f]\n", best_wrong);
  }
}

void ExpectTable1(double distance_m) {
  const auto& appearances = synthetic::Appearances();
  ASSERT_GE(appearances.size(), 4u) << "at least 4 labelled appearances";
  std::vector<std::shared_ptr<const AppearanceModel>> models;
  std::vector<std::vector<SyntheticFrame>> sequences;
  for (std::size_t i = 0; i < appearances.size(); ++i) {
    models.push_back(synthetic::BuildModel(appearances[i]));
    ASSERT_NE(models.back(), nullptr);
    sequences.push_back(synthetic::MakeSequence(
        appearances[i], synthetic::TestWall(), distance_m, kTestFrames, kFirstAngleDeg, kNoiseSigma,
        /*seed=*/100 * i + static_cast<std::uint64_t>(std::lround(distance_m * 10))));
  }
  std::vector<std::vector<Cell>> cells(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    for (const auto& sequence : sequences) cells[m].push_back(Run(models[m], sequence));
  }
  Print(distance_m, appearances, cells);
  for (std::size_t m = 0; m < models.size(); ++m) {
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      const Cell& c = cells[m][s];
      const std::string pair = appearances[m].name + " model, " + appearances[s].name + " turn";
      if (m == s) {
        EXPECT_GE(synthetic::Fraction(c.visible_accepted, c.visible), kMinRightVisible) << pair;
        EXPECT_LE(synthetic::Fraction(c.back_accepted, c.back), kMaxRightBack) << pair;
      } else {
        EXPECT_LE(synthetic::Fraction(c.accepted, c.frames), kMaxWrong) << pair;
      }
    }
  }
}

TEST(AcceptanceTest, Table1aAt1_0m) { ExpectTable1(1.0); }
TEST(AcceptanceTest, Table1bAt1_5m) { ExpectTable1(1.5); }
TEST(AcceptanceTest, Table1cAt2_0m) { ExpectTable1(2.0); }
TEST(AcceptanceTest, Table1dAt2_5m) { ExpectTable1(2.5); }

}  // namespace
}  // namespace pmf::target_id
