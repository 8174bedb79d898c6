// Greedy (the paper) against Hungarian association on score matrices: where
// greedy is suboptimal, rectangular matrices, the threshold, ties.
#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace {

constexpr double kThreshold = 0.2;

double Total(const std::vector<double>& scores, int cols, const std::vector<int>& row_to_col) {
  double total = 0.0;
  for (std::size_t r = 0; r < row_to_col.size(); ++r) {
    if (row_to_col[r] >= 0) total += scores[r * cols + row_to_col[r]];
  }
  return total;
}

// Best total over every matching of pairs >= threshold, by exhaustion.
double BruteForceBest(const std::vector<double>& scores, int rows, int cols, double threshold) {
  std::vector<char> used(cols, 0);
  std::function<double(int)> best = [&](int r) -> double {
    if (r == rows) return 0.0;
    double b = best(r + 1);  // row r unassigned
    for (int c = 0; c < cols; ++c) {
      if (used[c] || !(scores[r * cols + c] >= threshold)) continue;
      used[c] = 1;
      b = std::max(b, scores[r * cols + c] + best(r + 1));
      used[c] = 0;
    }
    return b;
  };
  return best(0);
}

void ExpectValid(const std::vector<double>& scores, int rows, int cols,
                 const std::vector<int>& row_to_col) {
  ASSERT_EQ(static_cast<int>(row_to_col.size()), rows);
  std::vector<char> used(cols, 0);
  for (int r = 0; r < rows; ++r) {
    const int c = row_to_col[r];
    if (c < 0) continue;
    ASSERT_LT(c, cols);
    EXPECT_FALSE(used[c]) << "column " << c << " used twice";
    used[c] = 1;
    EXPECT_GE(scores[r * cols + c], kThreshold) << "row " << r << " took a pair below threshold";
  }
}

TEST(AssignmentTest, HungarianBeatsGreedyWhereGreedyIsSuboptimal) {
  // Greedy takes (0, 0) = 0.9 first and leaves row 1 only 0.1, below the
  // threshold: total 0.9. Hungarian pairs (0, 1) + (1, 0) = 1.6.
  const std::vector<double> scores = {0.9, 0.8,  //
                                      0.8, 0.1};
  const std::vector<int> greedy = AssignGreedy(scores, 2, 2, kThreshold);
  const std::vector<int> hungarian = AssignHungarian(scores, 2, 2, kThreshold);
  EXPECT_EQ(greedy, (std::vector<int>{0, -1}));
  EXPECT_EQ(hungarian, (std::vector<int>{1, 0}));
  EXPECT_NEAR(Total(scores, 2, hungarian), 1.6, 1e-12);
}

TEST(AssignmentTest, HungarianNeverAssignsBelowThreshold) {
  // The full assignment (0, 0) + (1, 1) maximises the raw sum (0.95), but
  // 0.05 is below the threshold: row 1 stays unassigned.
  const std::vector<double> scores = {0.9, 0.1,  //
                                      0.1, 0.05};
  EXPECT_EQ(AssignHungarian(scores, 2, 2, kThreshold), (std::vector<int>{0, -1}));
  // The raw maximum 0.19 + 0.19 = 0.38 > 0.3 is all below threshold.
  const std::vector<double> lures = {0.3, 0.19,  //
                                     0.19, 0.0};
  EXPECT_EQ(AssignHungarian(lures, 2, 2, kThreshold), (std::vector<int>{0, -1}));
  const std::vector<double> none = {0.1, 0.19, 0.0};
  EXPECT_EQ(AssignHungarian(none, 1, 3, kThreshold), (std::vector<int>{-1}));
  EXPECT_EQ(AssignGreedy(none, 1, 3, kThreshold), (std::vector<int>{-1}));
}

TEST(AssignmentTest, HungarianMatchesExhaustiveSearchOnRectangularMatrices) {
  std::mt19937 rng(/*seed=*/7);
  std::uniform_real_distribution<double> score(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 5;
    const int cols = 1 + (trial / 5) % 6;
    std::vector<double> scores(rows * cols);
    for (double& s : scores) s = score(rng);
    const std::vector<int> hungarian = AssignHungarian(scores, rows, cols, kThreshold);
    const std::vector<int> greedy = AssignGreedy(scores, rows, cols, kThreshold);
    ExpectValid(scores, rows, cols, hungarian);
    ExpectValid(scores, rows, cols, greedy);
    const double best = BruteForceBest(scores, rows, cols, kThreshold);
    EXPECT_NEAR(Total(scores, cols, hungarian), best, 1e-9) << rows << "x" << cols;
    EXPECT_LE(Total(scores, cols, greedy), best + 1e-9);
  }
}

TEST(AssignmentTest, GreedyTiesGoToLowerRowThenOlderColumn) {
  const std::vector<double> scores = {0.5, 0.5, 0.5,  //
                                      0.5, 0.5, 0.5};
  EXPECT_EQ(AssignGreedy(scores, 2, 3, kThreshold), (std::vector<int>{0, 1}));
}

TEST(AssignmentTest, EmptySidesAssignNothing) {
  EXPECT_TRUE(AssignGreedy({}, 0, 4, kThreshold).empty());
  EXPECT_TRUE(AssignHungarian({}, 0, 4, kThreshold).empty());
  EXPECT_EQ(AssignGreedy({}, 3, 0, kThreshold), (std::vector<int>{-1, -1, -1}));
  EXPECT_EQ(AssignHungarian({}, 3, 0, kThreshold), (std::vector<int>{-1, -1, -1}));
}

}  // namespace
}  // namespace pmf::tracking
