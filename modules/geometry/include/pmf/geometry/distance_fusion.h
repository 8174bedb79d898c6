// Two independent estimates of one distance, each with its standard
// deviation, combined by inverse-variance weighting: the minimum-variance
// unbiased combination of independent unbiased estimates (the Gauss-Markov
// weights for two measurements of one quantity).
#pragma once

#include <optional>

namespace pmf::geometry {

struct DistanceEstimate {
  double distance_m = 0.0;  // [m]
  double sd_m = 0.0;        // [m] standard deviation, > 0
};

// D = (a/sa^2 + b/sb^2) / (1/sa^2 + 1/sb^2), sd = 1/sqrt(1/sa^2 + 1/sb^2);
// nullopt when they disagree by more than `gate_sd` times the standard
// deviation of their difference, sqrt(sa^2 + sb^2): then one of the two
// premises failed (feet not on the floor - a chair rung, a stair - or a limb
// badly placed) and averaging would only blend a wrong value in. Also nullopt
// for a non-positive or non-finite input.
std::optional<DistanceEstimate> FuseDistances(const DistanceEstimate& a, const DistanceEstimate& b,
                                              double gate_sd);

}  // namespace pmf::geometry
