#include "hungarian.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace internal {
namespace {

// rows <= cols. Potentials u (rows), v (cols); column j is matched to row
// match[j]; index 0 is the virtual start of each augmenting path, so rows
// and columns are 1-based here.
std::vector<int> SolveWide(std::span<const double> cost, int rows, int cols) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(rows + 1, 0.0), v(cols + 1, 0.0), min_slack(cols + 1);
  std::vector<int> match(cols + 1, 0), way(cols + 1, 0);
  std::vector<char> used(cols + 1);
  for (int i = 1; i <= rows; ++i) {
    match[0] = i;
    int j0 = 0;
    std::fill(min_slack.begin(), min_slack.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    // Dijkstra on reduced costs until a free column is reached.
    do {
      used[j0] = 1;
      const int i0 = match[j0];
      const double* row = cost.data() + static_cast<std::size_t>(i0 - 1) * cols;
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= cols; ++j) {
        if (used[j]) continue;
        const double slack = row[j - 1] - u[i0] - v[j];
        if (slack < min_slack[j]) {
          min_slack[j] = slack;
          way[j] = j0;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[j]) {
          u[match[j]] += delta;
          v[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (match[j0] != 0);
    // Flip the augmenting path.
    do {
      const int j1 = way[j0];
      match[j0] = match[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(rows, -1);
  for (int j = 1; j <= cols; ++j) {
    if (match[j] != 0) row_to_col[match[j] - 1] = j - 1;
  }
  return row_to_col;
}

}  // namespace

std::vector<int> SolveMinCostAssignment(std::span<const double> cost, int rows, int cols) {
  if (rows <= 0 || cols <= 0) return std::vector<int>(std::max(rows, 0), -1);
  if (rows <= cols) return SolveWide(cost, rows, cols);
  std::vector<double> transposed(cost.size());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) transposed[c * rows + r] = cost[r * cols + c];
  }
  const std::vector<int> col_to_row = SolveWide(transposed, cols, rows);
  std::vector<int> row_to_col(rows, -1);
  for (int c = 0; c < cols; ++c) {
    if (col_to_row[c] >= 0) row_to_col[col_to_row[c]] = c;
  }
  return row_to_col;
}

}  // namespace internal

std::vector<int> AssignGreedy(std::span<const double> scores, int rows, int cols,
                              double threshold) {
  struct Pair {
    double score;
    int row, col;
  };
  std::vector<Pair> pairs;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double s = scores[r * cols + c];
      if (s >= threshold) pairs.push_back({s, r, c});  // false for NaN
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.row != b.row) return a.row < b.row;
    return a.col < b.col;
  });
  std::vector<int> row_to_col(std::max(rows, 0), -1);
  std::vector<char> col_used(std::max(cols, 0), 0);
  for (const Pair& p : pairs) {
    if (row_to_col[p.row] >= 0 || col_used[p.col]) continue;
    row_to_col[p.row] = p.col;
    col_used[p.col] = 1;
  }
  return row_to_col;
}

std::vector<int> AssignHungarian(std::span<const double> scores, int rows, int cols,
                                 double threshold) {
  // Maximum score = minimum cost -score. A pair below the threshold costs 0,
  // the same as leaving both sides free: any thresholded matching extends to
  // a full assignment at no greater cost, so the optimum, less its
  // below-threshold pairs, is the best thresholded matching.
  std::vector<double> cost(scores.size());
  for (std::size_t k = 0; k < scores.size(); ++k) {
    cost[k] = scores[k] >= threshold ? -scores[k] : 0.0;
  }
  std::vector<int> row_to_col = internal::SolveMinCostAssignment(cost, rows, cols);
  for (int r = 0; r < rows; ++r) {
    const int c = row_to_col[r];
    if (c >= 0 && !(scores[r * cols + c] >= threshold)) row_to_col[r] = -1;
  }
  return row_to_col;
}

}  // namespace pmf::tracking
