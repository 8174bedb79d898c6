#include "pmf/color/hue_kmeans.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

namespace pmf::color {
namespace {

// Lloyd stops once no centre moves more than this: a quarter of one 8-bit
// level (1 / 255 / 4) in value or chroma, far below anything NameColor can tell apart.
constexpr double kConvergedShift = 1.0 / 1020.0;

double SquaredDistance(const ConePoint& p, const ConePoint& q) {
  const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
  return dx * dx + dy * dy + dz * dz;
}

// A double in [0, 1) from the generator's raw 32-bit output: std::mt19937's
// sequence is fixed by the standard, its distributions are not.
double Uniform(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

struct Nearest {
  int index = 0;
  double squared_distance = 0.0;
};

Nearest NearestCentre(const ConePoint& point, const std::vector<ConePoint>& centres) {
  Nearest nearest{0, std::numeric_limits<double>::infinity()};
  for (std::size_t c = 0; c < centres.size(); ++c) {
    const double d = SquaredDistance(point, centres[c]);
    if (d < nearest.squared_distance) nearest = {static_cast<int>(c), d};
  }
  return nearest;
}

// k-means++: each next centre drawn with probability proportional to the
// squared distance to the nearest centre so far; stops early when every
// point already coincides with a centre.
std::vector<ConePoint> SeedCentres(std::span<const ConePoint> points, int clusters,
                                   std::mt19937& rng) {
  std::vector<ConePoint> centres;
  const auto first = static_cast<std::size_t>(Uniform(rng) * static_cast<double>(points.size()));
  centres.push_back(points[first]);
  std::vector<double> distance(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    distance[i] = SquaredDistance(points[i], centres[0]);
  while (static_cast<int>(centres.size()) < clusters) {
    double total = 0.0;
    for (const double d : distance) total += d;
    if (total <= 0.0) break;
    double target = Uniform(rng) * total;
    std::size_t chosen = points.size() - 1;
    for (std::size_t i = 0; i < points.size(); ++i) {
      target -= distance[i];
      if (target < 0.0 && distance[i] > 0.0) {
        chosen = i;
        break;
      }
    }
    centres.push_back(points[chosen]);
    for (std::size_t i = 0; i < points.size(); ++i) {
      distance[i] = std::min(distance[i], SquaredDistance(points[i], centres.back()));
    }
  }
  return centres;
}

// Means of the points of each label; a centre that lost all its points stays
// put. Returns the largest distance a centre moved.
double UpdateCentres(std::span<const ConePoint> points, const std::vector<int>& labels,
                     std::vector<ConePoint>* centres) {
  std::vector<double> sums(centres->size() * 3, 0.0);
  std::vector<int> counts(centres->size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = static_cast<std::size_t>(labels[i]);
    sums[3 * c] += points[i].x;
    sums[3 * c + 1] += points[i].y;
    sums[3 * c + 2] += points[i].z;
    ++counts[c];
  }
  double max_shift_squared = 0.0;
  for (std::size_t c = 0; c < centres->size(); ++c) {
    if (counts[c] == 0) continue;
    const double n = counts[c];
    const ConePoint moved = {static_cast<float>(sums[3 * c] / n),
                             static_cast<float>(sums[3 * c + 1] / n),
                             static_cast<float>(sums[3 * c + 2] / n)};
    max_shift_squared = std::max(max_shift_squared, SquaredDistance(moved, (*centres)[c]));
    (*centres)[c] = moved;
  }
  return std::sqrt(max_shift_squared);
}

KMeansResult Lloyd(std::span<const ConePoint> points, std::vector<ConePoint> centres,
                   int max_iterations) {
  KMeansResult result;
  result.labels.assign(points.size(), -1);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    bool changed = false;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const int label = NearestCentre(points[i], centres).index;
      changed = changed || label != result.labels[i];
      result.labels[i] = label;
    }
    if (!changed) break;
    if (UpdateCentres(points, result.labels, &centres) < kConvergedShift) break;
  }
  // Labels and sum of squares against the final centres.
  result.sum_of_squares = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Nearest nearest = NearestCentre(points[i], centres);
    result.labels[i] = nearest.index;
    result.sum_of_squares += nearest.squared_distance;
  }
  result.centres = std::move(centres);
  return result;
}

}  // namespace

ConePoint ToCone(const Hsv& hsv) {
  const double chroma = static_cast<double>(hsv.saturation) * hsv.value;
  const double hue_rad = hsv.hue_deg * std::numbers::pi / 180.0;
  return {static_cast<float>(chroma * std::cos(hue_rad)),
          static_cast<float>(chroma * std::sin(hue_rad)), hsv.value};
}

float ConeHueDeg(const ConePoint& point) {
  if (point.x == 0.0f && point.y == 0.0f) return 0.0f;
  float hue = static_cast<float>(std::atan2(point.y, point.x) * 180.0 / std::numbers::pi);
  if (hue < 0.0f) hue += 360.0f;
  return hue >= 360.0f ? 0.0f : hue;
}

KMeansResult ConeKMeans(std::span<const ConePoint> points, const KMeansOptions& options) {
  if (points.empty()) return {};
  std::mt19937 rng(options.seed);
  KMeansResult best;
  best.sum_of_squares = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    KMeansResult result =
        Lloyd(points, SeedCentres(points, options.clusters, rng), options.max_iterations);
    if (result.sum_of_squares < best.sum_of_squares) best = std::move(result);
  }
  return best;
}

}  // namespace pmf::color
