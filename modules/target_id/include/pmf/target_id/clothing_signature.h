// The colours of a person's shirt and trousers as the identifier compares
// them (issue 20; paper 000's Fig. 8 conclusion: colour alone fails when two
// people dress alike, SIFT alone fails at a distance, so each checks the
// other). The colours are the clothing stage's dominant clusters
// (modules/color, reference.md 3.5) in the torso and thigh regions that the
// pose keypoints place: the torso/legs layout, not a split of the box.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace pmf::target_id {

struct ColourCluster {
  cv::Vec3f lab;       // CIELAB (D65): L* in [0, 100], a*, b* (as color::RgbToLab gives)
  float fraction = 0;  // > 0: the cluster's share of its region (or of the pooled regions)
};

struct ClothingSignature {
  std::vector<ColourCluster> shirt;     // empty: not seen
  std::vector<ColourCluster> trousers;  // empty: not seen
  bool empty() const { return shirt.empty() && trousers.empty(); }
};

// The least cost of moving one set's colour onto the other's (earth mover's
// distance with CIE76 dE*ab as ground distance, fractions normalised per
// set; greedy on the nearest pairs, exact enough for <= a few dozen
// clusters) [dE*ab]. nullopt when either set is empty.
std::optional<double> ColourDistance(const std::vector<ColourCluster>& a,
                                     const std::vector<ColourCluster>& b);

// The larger of the shirt and trouser distances over the regions seen in
// both [dE*ab]: a person matches when both garments do. nullopt when no
// region is seen in both.
std::optional<double> ClothingDistance(const ClothingSignature& model,
                                       const ClothingSignature& candidate);

// Adds `more` to a model's pooled signature (the frames of a turn), keeping
// at most `max_clusters` per garment: when full, every other cluster is
// dropped, so a long turn stays a regular sample of its frames.
void PoolSignature(const ClothingSignature& more, int max_clusters, ClothingSignature* pooled);

}  // namespace pmf::target_id
