// k-means on circular hue (reference.md 3.5) done in the HSV cone, so that
// hue wraps around exactly and colourless pixels need no special case.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "pmf/color/color_space.h"

namespace pmf::color {

// A pixel as a point of the HSV cone: (C cos H, C sin H, V) with C = S * V,
// the HSV chroma (max - min) / 255.
//  - Hue is an angle, so 359 deg and 1 deg are neighbours in the plane and
//    their mean points at 0 deg: the wrap-around is exact, with no seam to
//    handle (k-means on the raw hue number would put them 358 apart).
//  - Gray, white and black pixels have C = 0 and sit on the axis whatever
//    their (meaningless, noisy) hue, ordered by V; dark pixels have small C
//    too, since C <= V, so shadow noise does not scatter around the hue
//    circle the way it does in the HSV cylinder (S cos H, S sin H, V).
// The three coordinates share one scale ([0, 1] chroma radius and value
// height), the cone's natural proportions. A cluster centre's angle is the
// chroma-weighted circular mean of its pixels' hues.
struct ConePoint {
  float x = 0.0f;  // C cos H
  float y = 0.0f;  // C sin H
  float z = 0.0f;  // V
};

ConePoint ToCone(const Hsv& hsv);
// Angle of the point around the axis [deg] in [0, 360); 0 on the axis.
float ConeHueDeg(const ConePoint& point);

struct KMeansOptions {
  int clusters = 3;         // k
  int max_iterations = 20;  // Lloyd iterations per attempt
  int attempts = 3;         // k-means++ seedings; the lowest within-cluster sum of squares wins
  std::uint32_t seed = 1;   // std::mt19937 seed: same input, same clusters
};

struct KMeansResult {
  std::vector<ConePoint> centres;
  std::vector<int> labels;  // per input point, index into centres
  double sum_of_squares = 0.0;
};

// Lloyd's k-means with k-means++ seeding (Arthur and Vassilvitskii 2007) from
// a fixed-seed generator: deterministic, no global RNG state touched. Returns
// fewer than `clusters` centres when the points have fewer distinct values;
// nothing for no points. Options are assumed valid (k, iterations, attempts >= 1).
KMeansResult ConeKMeans(std::span<const ConePoint> points, const KMeansOptions& options);

}  // namespace pmf::color
