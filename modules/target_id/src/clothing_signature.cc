#include "pmf/target_id/clothing_signature.h"

#include <algorithm>
#include <tuple>

namespace pmf::target_id {
namespace {

std::vector<ColourCluster> Normalised(const std::vector<ColourCluster>& set) {
  double total = 0;
  for (const ColourCluster& c : set) total += std::max(0.0f, c.fraction);
  std::vector<ColourCluster> out = set;
  for (ColourCluster& c : out) {
    c.fraction = total > 0 ? static_cast<float>(std::max(0.0f, c.fraction) / total)
                           : 1.0f / static_cast<float>(set.size());
  }
  return out;
}

void PoolInto(const std::vector<ColourCluster>& more, int max_clusters,
              std::vector<ColourCluster>* pooled) {
  pooled->insert(pooled->end(), more.begin(), more.end());
  while (static_cast<int>(pooled->size()) > std::max(1, max_clusters)) {
    std::vector<ColourCluster> thinned;
    for (std::size_t i = 0; i < pooled->size(); i += 2) thinned.push_back((*pooled)[i]);
    *pooled = std::move(thinned);
  }
}

}  // namespace

std::optional<double> ColourDistance(const std::vector<ColourCluster>& a,
                                     const std::vector<ColourCluster>& b) {
  if (a.empty() || b.empty()) return std::nullopt;
  std::vector<ColourCluster> from = Normalised(a), to = Normalised(b);
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  pairs.reserve(from.size() * to.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    for (std::size_t j = 0; j < to.size(); ++j) {
      pairs.emplace_back(cv::norm(from[i].lab - to[j].lab), i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  double cost = 0;
  for (const auto& [distance, i, j] : pairs) {
    const float moved = std::min(from[i].fraction, to[j].fraction);
    if (moved <= 0) continue;
    cost += moved * distance;
    from[i].fraction -= moved;
    to[j].fraction -= moved;
  }
  return cost;
}

std::optional<double> ClothingDistance(const ClothingSignature& model,
                                       const ClothingSignature& candidate) {
  const std::optional<double> shirt = ColourDistance(model.shirt, candidate.shirt);
  const std::optional<double> trousers = ColourDistance(model.trousers, candidate.trousers);
  if (shirt && trousers) return std::max(*shirt, *trousers);
  return shirt ? shirt : trousers;
}

void PoolSignature(const ClothingSignature& more, int max_clusters, ClothingSignature* pooled) {
  PoolInto(more.shirt, max_clusters, &pooled->shirt);
  PoolInto(more.trousers, max_clusters, &pooled->trousers);
}

}  // namespace pmf::target_id
