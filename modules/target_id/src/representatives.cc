#include "pmf/target_id/representatives.h"

#include <algorithm>

namespace pmf::target_id {
namespace {

// Sum over frames of how much row `candidate` would raise the best count.
long long Gain(const std::vector<int>& row, const std::vector<int>& best) {
  long long gain = 0;
  for (std::size_t j = 0; j < row.size() && j < best.size(); ++j) {
    gain += std::max(0, row[j] - best[j]);
  }
  return gain;
}

}  // namespace

std::vector<int> SelectRepresentatives(const std::vector<std::vector<int>>& matches, int count) {
  const int rows = static_cast<int>(matches.size());
  const std::size_t cols = rows > 0 ? matches.front().size() : 0;
  std::vector<int> best(cols, 0);  // max_{i in S} m_ij so far
  std::vector<bool> taken(rows, false);
  std::vector<int> chosen;
  while (static_cast<int>(chosen.size()) < std::min(count, rows)) {
    int pick = -1;
    long long pick_gain = -1;
    for (int i = 0; i < rows; ++i) {
      if (taken[i]) continue;
      const long long gain = Gain(matches[i], best);
      if (gain > pick_gain) {
        pick = i;
        pick_gain = gain;
      }
    }
    taken[pick] = true;
    chosen.push_back(pick);
    for (std::size_t j = 0; j < cols && j < matches[pick].size(); ++j) {
      best[j] = std::max(best[j], matches[pick][j]);
    }
  }
  return chosen;
}

long long Coverage(const std::vector<std::vector<int>>& matches, const std::vector<int>& chosen) {
  long long total = 0;
  const std::size_t cols = matches.empty() ? 0 : matches.front().size();
  for (std::size_t j = 0; j < cols; ++j) {
    int best = 0;
    for (int i : chosen) {
      if (i >= 0 && i < static_cast<int>(matches.size()) && j < matches[i].size()) {
        best = std::max(best, matches[i][j]);
      }
    }
    total += best;
  }
  return total;
}

}  // namespace pmf::target_id
