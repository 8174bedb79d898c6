// Representative images by greedy maximisation of paper 000 eq. 2,
// sum_j max_{i in S} m_ij, on hand-built match matrices.
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/target_id/representatives.h"

namespace pmf::target_id {
namespace {

using Matrix = std::vector<std::vector<int>>;

// The best `count`-subset by exhaustive search (small matrices only).
long long BestCoverage(const Matrix& m, int count) {
  const int rows = static_cast<int>(m.size());
  std::vector<bool> pick(rows, false);
  std::fill(pick.begin(), pick.begin() + count, true);
  long long best = 0;
  do {
    std::vector<int> chosen;
    for (int i = 0; i < rows; ++i) {
      if (pick[i]) chosen.push_back(i);
    }
    best = std::max(best, Coverage(m, chosen));
  } while (std::prev_permutation(pick.begin(), pick.end()));
  return best;
}

TEST(RepresentativesTest, CoverageIsSumOfBestPerFrame) {
  const Matrix m = {{5, 0, 1}, {1, 4, 0}, {0, 2, 3}};
  EXPECT_EQ(Coverage(m, {}), 0);
  EXPECT_EQ(Coverage(m, {0}), 6);
  EXPECT_EQ(Coverage(m, {0, 1}), 5 + 4 + 1);
  EXPECT_EQ(Coverage(m, {0, 1, 2}), 5 + 4 + 3);
}

TEST(RepresentativesTest, GreedyTakesTheLargestGainEachStep) {
  // Model images facing front (0), left (1), back (2), right (3); frames of
  // the second turn: front, front-left, left, back, right. Image 0 covers
  // the most alone (75); then left adds 8 - 2 = 6, more than back (5) or
  // right (7 - 3 = 4).
  const Matrix m = {
      {40, 30, 2, 0, 3},  // front
      {5, 9, 8, 0, 0},    // left
      {0, 0, 0, 5, 0},    // back
      {4, 0, 0, 0, 7},    // right
  };
  const std::vector<int> chosen = SelectRepresentatives(m, /*count=*/2);
  ASSERT_EQ(chosen.size(), 2u);
  EXPECT_EQ(chosen[0], 0);
  EXPECT_EQ(chosen[1], 1);
  EXPECT_EQ(Coverage(m, chosen), 40 + 30 + 8 + 0 + 3);
}

TEST(RepresentativesTest, MatchesExhaustiveSearchOnSmallTurns) {
  std::mt19937 rng(/*seed=*/7);
  std::uniform_int_distribution<int> count(0, 60);
  for (int trial = 0; trial < 20; ++trial) {
    Matrix m(8, std::vector<int>(12));
    for (auto& row : m) {
      for (int& v : row) v = count(rng);
    }
    const std::vector<int> chosen = SelectRepresentatives(m, /*count=*/3);
    ASSERT_EQ(chosen.size(), 3u);
    const long long best = BestCoverage(m, 3);
    // Greedy on a facility-location objective: at least (1 - 1/e) of the best.
    EXPECT_GE(Coverage(m, chosen), 0.632 * best) << "trial " << trial;
    EXPECT_LE(Coverage(m, chosen), best);
  }
}

TEST(RepresentativesTest, DistinctAndFilledEvenWithoutGain) {
  const Matrix m = {{3, 3}, {3, 3}, {0, 0}, {1, 1}};
  const std::vector<int> chosen = SelectRepresentatives(m, /*count=*/3);
  EXPECT_EQ(chosen, (std::vector<int>{0, 1, 2}));  // 1 and 2 add nothing: lowest index first
}

TEST(RepresentativesTest, NoMoreThanThereAreImages) {
  const Matrix m = {{1, 2}, {2, 1}};
  EXPECT_EQ(SelectRepresentatives(m, /*count=*/6).size(), 2u);
  EXPECT_TRUE(SelectRepresentatives({}, /*count=*/6).empty());
  EXPECT_TRUE(SelectRepresentatives(m, /*count=*/0).empty());
}

}  // namespace
}  // namespace pmf::target_id
