#include "pmf/color/dominant_colors.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <string>
#include <utility>

#include "pmf/color/color_space.h"
#include "pmf/color/hue_kmeans.h"
#include "pmf/color/skin.h"

namespace pmf::color {
namespace {

// Bounds that keep a config sane; the defaults are documented in the header.
constexpr int kMaxClusters = 16;
constexpr int kMaxSamples = 1 << 20;  // [px] a 1024 x 1024 region unsampled
constexpr int kMaxIterations = 1000;
constexpr int kMaxAttempts = 100;
constexpr std::uint32_t kKMeansSeed = 1;  // any fixed value: determinism is what matters
// [CIELAB L*] how much lighter than a black cluster a dark hue must be to be
// read as the same fabric where the light falls (PutShadowedHueFirst): about
// two just-noticeable lightness steps. Noise alone does not make it: the
// achromatic test's blue-black patch (25, 25, 40) with noise sigma 6 splits
// into black (L* 10.0, 69 %) and midnight blue (L* 8.6, 31 %), the hue no
// lighter than the black; the folds and lit parts of half A's navy and
// burgundy garments are 6-15 apart.
constexpr float kLitOverShadowLightness = 5.0f;

struct Sample {
  cv::Vec3b rgb;
  Hsv hsv;
  bool edge = false;  // outside the region's central half (both axes): where the fabric shows
};

// Accumulated pixels of one cluster.
struct ClusterSums {
  int count = 0;
  int edge_count = 0;
  cv::Vec3d rgb{0.0, 0.0, 0.0};
  double saturation = 0.0;
  double value = 0.0;
  double cone_x = 0.0;  // sum of C cos H: with cone_y, the chroma-weighted circular mean
  double cone_y = 0.0;

  void Add(const Sample& sample, const ConePoint& point) {
    ++count;
    if (sample.edge) ++edge_count;
    rgb += cv::Vec3d(sample.rgb[0], sample.rgb[1], sample.rgb[2]);
    saturation += sample.hsv.saturation;
    value += sample.hsv.value;
    cone_x += point.x;
    cone_y += point.y;
  }
  void Add(const ClusterSums& other) {
    count += other.count;
    edge_count += other.edge_count;
    rgb += other.rgb;
    saturation += other.saturation;
    value += other.value;
    cone_x += other.cone_x;
    cone_y += other.cone_y;
  }
  cv::Vec3b MeanRgb() const {
    auto mean = [this](double sum) {
      return static_cast<unsigned char>(std::clamp(std::lround(sum / count), 0L, 255L));
    };
    return {mean(rgb[0]), mean(rgb[1]), mean(rgb[2])};
  }
};

struct Cluster {
  ClusterSums sums;
  NamedColor named;  // of sums.MeanRgb()
  Lab lab;
};

core::Status CheckInput(const cv::Mat& bgr, const cv::Rect& roi) {
  if (bgr.empty()) return absl::InvalidArgumentError("color: empty image");
  if (bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("color: image must be 8-bit BGR (CV_8UC3), got type " +
                                      std::to_string(bgr.type()));
  }
  if (roi.width <= 0 || roi.height <= 0) {
    return absl::InvalidArgumentError("color: empty region " + std::to_string(roi.width) + "x" +
                                      std::to_string(roi.height));
  }
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  if ((roi & image) != roi) {
    return absl::InvalidArgumentError(
        "color: region (" + std::to_string(roi.x) + ", " + std::to_string(roi.y) + ", " +
        std::to_string(roi.width) + "x" + std::to_string(roi.height) + ") is not inside the " +
        std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " image");
  }
  return absl::OkStatus();
}

// All pixels of `roi`, or a regular nx x ny grid of at most `max_samples`
// cell-centre pixels: deterministic and spread over the whole region.
std::vector<Sample> SamplePixels(const cv::Mat& bgr, const cv::Rect& roi, int max_samples,
                                 const SceneLight& light) {
  int nx = roi.width, ny = roi.height;
  if (static_cast<long long>(nx) * ny > max_samples) {
    const double step = std::sqrt(static_cast<double>(nx) * ny / max_samples);
    nx = std::clamp(static_cast<int>(nx / step), 1, std::min(roi.width, max_samples));
    ny = std::clamp(max_samples / nx, 1, roi.height);
  }
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    const int y = roi.y + static_cast<int>((j + 0.5) * roi.height / ny);
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int i = 0; i < nx; ++i) {
      const cv::Vec3b bgr_pixel = row[roi.x + static_cast<int>((i + 0.5) * roi.width / nx)];
      const cv::Vec3b rgb = light.Correct({bgr_pixel[2], bgr_pixel[1], bgr_pixel[0]});
      const bool edge = 4 * i < nx || 4 * i >= 3 * nx || 4 * j < ny || 4 * j >= 3 * ny;
      samples.push_back({rgb, RgbToHsv(rgb), edge});
    }
  }
  return samples;
}

// Drops skin-coloured samples when at least `min_share` of them are not skin;
// otherwise (a region that is mostly skin-toned: a beige shirt, or bare
// skin) keeps every sample, so a region always gets its colours.
void DropSkin(float min_share, std::vector<Sample>* samples) {
  const auto skin = std::count_if(samples->begin(), samples->end(),
                                  [](const Sample& s) { return LooksLikeSkin(s.rgb); });
  const auto rest = static_cast<double>(samples->size() - static_cast<std::size_t>(skin));
  if (skin == 0 || rest < min_share * static_cast<double>(samples->size())) return;
  std::erase_if(*samples, [](const Sample& s) { return LooksLikeSkin(s.rgb); });
}

void Name(Cluster* cluster) {
  const cv::Vec3b rgb = cluster->sums.MeanRgb();
  cluster->named = NameColor(rgb);
  cluster->lab = RgbToLab(rgb);
}

std::vector<Cluster> ClusterSamples(const std::vector<Sample>& samples, const ColorConfig& config) {
  std::vector<ConePoint> points;
  points.reserve(samples.size());
  for (const Sample& sample : samples) points.push_back(ToCone(sample.hsv));
  const KMeansResult kmeans = ConeKMeans(points, {.clusters = config.clusters,
                                                  .max_iterations = config.max_iterations,
                                                  .attempts = config.attempts,
                                                  .seed = kKMeansSeed});
  std::vector<Cluster> clusters(kmeans.centres.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    clusters[static_cast<std::size_t>(kmeans.labels[i])].sums.Add(samples[i], points[i]);
  }
  std::erase_if(clusters, [](const Cluster& cluster) { return cluster.sums.count == 0; });
  for (Cluster& cluster : clusters) Name(&cluster);
  return clusters;
}

// Merges, closest pair first, clusters that would read as one colour: the
// same name, or mean colours within `merge_delta_e` (CIEDE2000).
void MergeSameColors(float merge_delta_e, std::vector<Cluster>* clusters) {
  while (clusters->size() > 1) {
    std::size_t best_i = 0, best_j = 0;
    float best_distance = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < clusters->size(); ++i) {
      for (std::size_t j = i + 1; j < clusters->size(); ++j) {
        const Cluster& a = (*clusters)[i];
        const Cluster& b = (*clusters)[j];
        const float distance = DeltaE2000(a.lab, b.lab);
        const bool same = a.named.name == b.named.name || distance < merge_delta_e;
        if (same && distance < best_distance) {
          best_distance = distance;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (best_i == best_j) return;
    (*clusters)[best_i].sums.Add((*clusters)[best_j].sums);
    clusters->erase(clusters->begin() + static_cast<std::ptrdiff_t>(best_j));
    Name(&(*clusters)[best_i]);
  }
}

// Whether `cluster` holds at least `share` of the region's `total` samples.
bool Covers(const Cluster& cluster, float share, std::size_t total) {
  return cluster.sums.count >= share * static_cast<float>(total);
}

// The fabric's colour first: a print or logo sits inside the region, the
// fabric around it, so the colour with the most pixels at the region's
// edges (outside its central half) is the garment's, when it covers at least
// `min_share` of the region (below that it is more likely the background or
// an arm at the sides). Clusters are already largest first; on a plain
// garment the largest is also the edges' and nothing moves.
void PutFabricFirst(float min_share, std::size_t total, std::vector<Cluster>* clusters) {
  auto fabric = clusters->begin();
  for (auto it = clusters->begin(); it != clusters->end(); ++it) {
    if (Covers(*it, min_share, total) && it->sums.edge_count > fabric->sums.edge_count) {
      fabric = it;
    }
  }
  std::rotate(clusters->begin(), fabric, std::next(fabric));
}

// A black first colour gives way to a dark hue that covers at least
// `min_share` of the region (ColorConfig::min_shadowed_hue_share) and is
// lighter than the black by kLitOverShadowLightness: the same dark fabric,
// lit. The largest such hue is moved first.
void PutShadowedHueFirst(float min_share, float max_lightness, std::size_t total,
                         std::vector<Cluster>* clusters) {
  if (min_share <= 0.0f || clusters->empty() ||
      clusters->front().named.family != ColorFamily::kBlack) {
    return;
  }
  const float shadow_lightness = clusters->front().lab.l;
  for (auto it = std::next(clusters->begin()); it != clusters->end(); ++it) {
    const bool lit = it->lab.l >= shadow_lightness + kLitOverShadowLightness;
    if (Covers(*it, min_share, total) && lit && !IsAchromatic(it->named.family) &&
        it->lab.l <= max_lightness) {
      std::rotate(clusters->begin(), it, std::next(it));
      return;
    }
  }
}

// The reported colour: name and mean RGB of the cluster, its hue centre
// (chroma-weighted circular mean), mean S and V, and share of the samples.
NamedColor Describe(const Cluster& cluster, std::size_t total) {
  NamedColor named = cluster.named;
  const ClusterSums& sums = cluster.sums;
  named.hue_deg = ConeHueDeg({static_cast<float>(sums.cone_x), static_cast<float>(sums.cone_y), 0});
  named.saturation = static_cast<float>(sums.saturation / sums.count);
  named.value = static_cast<float>(sums.value / sums.count);
  named.fraction = static_cast<float>(sums.count) / static_cast<float>(total);
  return named;
}

}  // namespace

core::Status ColorConfig::Validate() const {
  if (clusters < 1 || clusters > kMaxClusters) {
    return absl::InvalidArgumentError("color clusters must be in [1, " +
                                      std::to_string(kMaxClusters) + "], got " +
                                      std::to_string(clusters));
  }
  if (max_samples < clusters || max_samples > kMaxSamples) {
    return absl::InvalidArgumentError("color max_samples must be in [clusters, " +
                                      std::to_string(kMaxSamples) + "], got " +
                                      std::to_string(max_samples));
  }
  if (max_iterations < 1 || max_iterations > kMaxIterations) {
    return absl::InvalidArgumentError("color max_iterations must be in [1, 1000], got " +
                                      std::to_string(max_iterations));
  }
  if (attempts < 1 || attempts > kMaxAttempts) {
    return absl::InvalidArgumentError("color attempts must be in [1, 100], got " +
                                      std::to_string(attempts));
  }
  if (!(merge_delta_e >= 0.0f && merge_delta_e <= 100.0f)) {
    return absl::InvalidArgumentError("color merge_delta_e must be in [0, 100]");
  }
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("color min_keypoint_score must be in [0, 1)");
  }
  if (!(min_garment_share > 0.0f && min_garment_share <= 1.0f)) {
    return absl::InvalidArgumentError("color min_garment_share must be in (0, 1]");
  }
  if (!(min_fabric_share >= 0.0f && min_fabric_share <= 1.0f)) {
    return absl::InvalidArgumentError("color min_fabric_share must be in [0, 1]");
  }
  if (!(min_shadowed_hue_share >= 0.0f && min_shadowed_hue_share <= 1.0f)) {
    return absl::InvalidArgumentError("color min_shadowed_hue_share must be in [0, 1]");
  }
  if (!(shadowed_hue_max_lightness >= 0.0f && shadowed_hue_max_lightness <= 100.0f)) {
    return absl::InvalidArgumentError("color shadowed_hue_max_lightness must be in [0, 100]");
  }
  return light.Validate();
}

core::StatusOr<std::vector<NamedColor>> DominantColors(const cv::Mat& bgr, const cv::Rect& roi,
                                                       const ColorConfig& config,
                                                       const SceneLight& light) {
  PMF_RETURN_IF_ERROR(config.Validate());
  PMF_RETURN_IF_ERROR(CheckInput(bgr, roi));
  try {
    std::vector<Sample> samples = SamplePixels(bgr, roi, config.max_samples, light);
    if (config.exclude_skin) DropSkin(config.min_garment_share, &samples);
    std::vector<Cluster> clusters = ClusterSamples(samples, config);
    MergeSameColors(config.merge_delta_e, &clusters);
    std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) {
      return a.sums.count > b.sums.count;
    });
    PutFabricFirst(config.min_fabric_share, samples.size(), &clusters);
    PutShadowedHueFirst(config.min_shadowed_hue_share, config.shadowed_hue_max_lightness,
                        samples.size(), &clusters);
    std::vector<NamedColor> colors;
    colors.reserve(clusters.size());
    for (const Cluster& cluster : clusters) colors.push_back(Describe(cluster, samples.size()));
    return colors;
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("color: OpenCV error: ") + e.what());
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("color: ") + e.what());
  }
}

}  // namespace pmf::color
