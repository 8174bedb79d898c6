// The Hungarian method (Kuhn-Munkres) with row potentials and shortest
// augmenting paths, as in Jonker and Volgenant (1987): O(n^2 m).
#pragma once

#include <span>
#include <vector>

namespace pmf::tracking::internal {

// Minimum total cost assignment of a rows x cols cost matrix (row-major,
// finite entries), rectangular either way: min(rows, cols) pairs are made.
// Returns, per row, its column or -1.
std::vector<int> SolveMinCostAssignment(std::span<const double> cost, int rows, int cols);

}  // namespace pmf::tracking::internal
