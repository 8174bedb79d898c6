// Representative model images (paper 000 section 3.4.1, eq. 2; reference.md
// 3.8): the set S of model images maximising sum_j max_{i in S} m_ij over a
// second turn sequence, m_ij = matches between model image i and frame j.
#pragma once

#include <vector>

namespace pmf::target_id {

// Greedy maximisation of eq. 2: start from the empty set, repeatedly add the
// model image that raises the sum the most (ties: the lowest index), until
// `count` are chosen or none is left. The objective is a facility-location
// function (monotone, submodular), so greedy is within 1 - 1/e of the best
// set; the exhaustive search is C(30, 6) = 593775 sets.
//
// `matches[i][j]` = m_ij >= 0, every row the same length. Returns distinct
// row indices in the order chosen; rows that add nothing are still chosen
// (lowest index first) so that there are min(count, rows) of them.
std::vector<int> SelectRepresentatives(const std::vector<std::vector<int>>& matches, int count);

// sum_j max_{i in chosen} matches[i][j]: the value eq. 2 maximises (0 for an
// empty set).
long long Coverage(const std::vector<std::vector<int>>& matches, const std::vector<int>& chosen);

}  // namespace pmf::target_id
