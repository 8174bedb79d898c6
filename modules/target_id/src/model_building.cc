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

namespace {

// The model image as the identifier would see it at each threshold distance:
// shrunk by model_distance / d (paper 3.3), features as of a candidate.
core::StatusOr<std::vector<Features>> SimulatedViews(const Region& region,
                                                     const AppearanceModelConfig& config) {
  std::vector<Features> views;
  for (double distance_m : config.threshold_distances_m) {
    const double scale = config.model_distance_m / distance_m;
    const Region shrunk = ShrinkRegion(region, std::min(1.0, scale));
    PMF_ASSIGN_OR_RETURN(Features seen, ExtractFeatures(shrunk.gray, shrunk.mask, config.match));
    views.push_back(std::move(seen));
  }
  return views;
}

// Which features to keep: the max_features keypoints that are still matched
// (homography inliers) at the farthest simulated distance, ties by response.
// Ranking by response alone keeps the fine print of a shirt seen at 1 m,
// which is below SIFT's smallest scale at 3 m (issue 20: 0 inliers at 3 m
// with the 150 strongest, 25 with all).
core::StatusOr<Features> KeepSurvivors(const Features& pool, const std::vector<Features>& views,
                                       const AppearanceModelConfig& config) {
  if (pool.size() <= config.match.max_features) return pool;
  std::vector<double> survives_to(pool.size(), 0.0);
  for (std::size_t v = 0; v < views.size(); ++v) {
    PMF_ASSIGN_OR_RETURN(const MatchCount count, CountMatches(pool, views[v], config.match));
    for (int i : count.model_inliers) {
      survives_to[i] = std::max(survives_to[i], config.threshold_distances_m[v]);
    }
  }
  std::vector<int> order(pool.size());
  for (int i = 0; i < pool.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (survives_to[a] != survives_to[b]) return survives_to[a] > survives_to[b];
    return pool.keypoints[a].response > pool.keypoints[b].response;
  });
  order.resize(config.match.max_features);
  return SelectFeatures(pool, order);
}

// Paper 3.3: the kept features matched against the simulated views are the
// predicted match counts; the threshold is a fraction of them.
core::StatusOr<ThresholdCurve> SimulateCurve(const Features& features,
                                             const std::vector<Features>& views,
                                             const AppearanceModelConfig& config) {
  std::vector<double> predicted;
  for (const Features& seen : views) {
    PMF_ASSIGN_OR_RETURN(const MatchCount count, CountMatches(features, seen, config.match));
    predicted.push_back(count.inliers);
  }
  return ThresholdCurve::Create(config.threshold_distances_m, std::move(predicted),
                                config.threshold_fraction, config.min_threshold);
}

}  // namespace

core::StatusOr<std::optional<ModelImage>> MakeModelImage(const Region& region, int turn_frame,
                                                         const AppearanceModelConfig& config) {
  PMF_ASSIGN_OR_RETURN(const Features pool,
                       ExtractFeatures(region.gray, region.mask, kModelKeypointPool));
  if (pool.size() < config.min_features) return std::nullopt;  // paper 3.2 step 4
  PMF_ASSIGN_OR_RETURN(const std::vector<Features> views, SimulatedViews(region, config));
  ModelImage image;
  image.turn_frame = turn_frame;
  image.size = region.gray.size();
  PMF_ASSIGN_OR_RETURN(image.features, KeepSurvivors(pool, views, config));
  PMF_ASSIGN_OR_RETURN(image.threshold, SimulateCurve(image.features, views, config));
  return image;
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
