#include "model_building.h"

#include <algorithm>
#include <utility>

namespace pmf::target_id {

// `count` of `frames` indices at regular intervals, the first one 0 (paper
// 3.2 step 2); all of them when there are no more than `count`.
std::vector<int> PickFrames(int frames, int count) {
  std::vector<int> picked;
  const int n = std::min(frames, count);
  for (int k = 0; k < n; ++k) {
    picked.push_back(static_cast<int>(static_cast<long long>(k) * frames / n));
  }
  return picked;
}

// Paper 3.3: the model image shrunk by model_distance / d stands in for the
// person at d; its matches against the model image are the prediction.
core::StatusOr<ThresholdCurve> SimulateCurve(const Region& region, const Features& features,
                                             const AppearanceModelConfig& config) {
  std::vector<double> predicted;
  for (double distance_m : config.threshold_distances_m) {
    const double scale = config.model_distance_m / distance_m;
    if (scale >= 1.0) {
      PMF_ASSIGN_OR_RETURN(const MatchCount self, CountMatches(features, features, config.match));
      predicted.push_back(self.inliers);
      continue;
    }
    const Region shrunk = ShrinkRegion(region, scale);
    PMF_ASSIGN_OR_RETURN(const Features seen,
                         ExtractFeatures(shrunk.gray, shrunk.mask, config.match));
    PMF_ASSIGN_OR_RETURN(const MatchCount count, CountMatches(features, seen, config.match));
    predicted.push_back(count.inliers);
  }
  return ThresholdCurve::Create(config.threshold_distances_m, std::move(predicted),
                                config.threshold_fraction, config.min_threshold);
}

// m_ij of eq. 2. With `skip_diagonal` (the second sequence is the model
// images themselves) an image's match with itself counts 0.
core::StatusOr<std::vector<std::vector<int>>> MatchMatrix(const std::vector<ModelImage>& images,
                                                          const std::vector<Features>& sequence,
                                                          const MatchConfig& config,
                                                          bool skip_diagonal) {
  std::vector<std::vector<int>> matches(images.size(), std::vector<int>(sequence.size(), 0));
  for (std::size_t i = 0; i < images.size(); ++i) {
    for (std::size_t j = 0; j < sequence.size(); ++j) {
      if (skip_diagonal && i == j) continue;
      PMF_ASSIGN_OR_RETURN(const MatchCount count,
                           CountMatches(images[i].features, sequence[j], config));
      matches[i][j] = count.inliers;
    }
  }
  return matches;
}

}  // namespace pmf::target_id
