#include "pmf/target_id/appearance_model.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "pmf/core/config_checks.h"
#include "pmf/target_id/representatives.h"
#include "region.h"

namespace pmf::target_id {
namespace {

// Far beyond any real use; a typo like 3e6 would make Build run for hours.
constexpr int kMaxModelImages = 1000;

core::Status CheckDistances(const std::vector<double>& distances_m) {
  if (distances_m.empty()) {
    return absl::InvalidArgumentError("appearance model threshold_distances_m is empty");
  }
  for (std::size_t i = 0; i < distances_m.size(); ++i) {
    PMF_RETURN_IF_ERROR(
        core::CheckPositive("appearance model", "threshold_distances_m", distances_m[i]));
    if (i > 0 && !(distances_m[i] > distances_m[i - 1])) {
      return absl::InvalidArgumentError(
          "appearance model threshold_distances_m must be strictly increasing");
    }
  }
  return absl::OkStatus();
}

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

// Keypoints found on a model image before the survivors are chosen: all of
// a 1280x960 torso at 1 m (~1000-1500 with OpenCV's defaults), bounded so a
// busy pattern cannot make the build quadratic.
constexpr int kModelKeypointPool = 2000;

core::StatusOr<Region> FrameRegion(std::span<const TurnFrame> turn, int index,
                                   const AppearanceModelConfig& config) {
  const TurnFrame& frame = turn[index];
  auto cut = CutRegion(frame.bgr, frame.depth_m, frame.box, config.foreground_depth_m,
                       config.foreground_tolerance_m);
  if (!cut.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("turn frame ", index, ": ", cut.status().message()));
  }
  return *std::move(cut);
}

// A turn frame as an input (the second sequence): as a candidate is seen.
core::StatusOr<Features> FrameFeatures(std::span<const TurnFrame> turn, int index,
                                       const AppearanceModelConfig& config) {
  PMF_ASSIGN_OR_RETURN(const Region region, FrameRegion(turn, index, config));
  return ExtractFeatures(region.gray, region.mask, config.match);
}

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
// with 150 strongest, 25 uncapped).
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

// Features of the turn frames not picked as model images (paper 3.4.1's
// "another image sequence" of a turn).
core::StatusOr<std::vector<Features>> SecondSequence(std::span<const TurnFrame> turn,
                                                     const std::vector<int>& picked,
                                                     const AppearanceModelConfig& config) {
  std::vector<Features> sequence;
  std::size_t next_picked = 0;
  for (int f = 0; f < static_cast<int>(turn.size()); ++f) {
    if (next_picked < picked.size() && picked[next_picked] == f) {
      ++next_picked;
      continue;
    }
    PMF_ASSIGN_OR_RETURN(Features features, FrameFeatures(turn, f, config));
    sequence.push_back(std::move(features));
  }
  return sequence;
}

core::StatusOr<std::vector<ModelImage>> ModelImages(std::span<const TurnFrame> turn,
                                                    const std::vector<int>& picked,
                                                    const AppearanceModelConfig& config) {
  std::vector<ModelImage> images;
  for (int f : picked) {
    PMF_ASSIGN_OR_RETURN(const Region region, FrameRegion(turn, f, config));
    PMF_ASSIGN_OR_RETURN(const Features pool,
                         ExtractFeatures(region.gray, region.mask, kModelKeypointPool));
    if (pool.size() < config.min_features) continue;  // paper 3.2 step 4
    PMF_ASSIGN_OR_RETURN(const std::vector<Features> views, SimulatedViews(region, config));
    ModelImage image;
    image.turn_frame = f;
    image.size = region.gray.size();
    PMF_ASSIGN_OR_RETURN(image.features, KeepSurvivors(pool, views, config));
    PMF_ASSIGN_OR_RETURN(image.threshold, SimulateCurve(image.features, views, config));
    images.push_back(std::move(image));
  }
  if (images.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "no usable model image: none of the ", picked.size(), " picked turn frames has ",
        config.min_features, " SIFT keypoints on the person (is the turn at ",
        config.foreground_depth_m, " m, with texture on the clothing?)"));
  }
  return images;
}

}  // namespace

core::Status AppearanceModelConfig::Validate() const {
  if (model_images < 1 || model_images > kMaxModelImages) {
    return absl::InvalidArgumentError(absl::StrCat("appearance model model_images must be in [1, ",
                                                   kMaxModelImages, "], got ", model_images));
  }
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("appearance model", "foreground_depth_m", foreground_depth_m));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("appearance model", "foreground_tolerance_m", foreground_tolerance_m));
  if (min_features < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("appearance model min_features must be >= 0, got ", min_features));
  }
  if (!(threshold_fraction > 0.0 && threshold_fraction <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "appearance model threshold_fraction must be in (0, 1], got ", threshold_fraction));
  }
  if (!(std::isfinite(min_threshold) && min_threshold >= 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("appearance model min_threshold must be >= 0, got ", min_threshold));
  }
  if (representatives < 1 || representatives > kMaxModelImages) {
    return absl::InvalidArgumentError(
        absl::StrCat("appearance model representatives must be in [1, ", kMaxModelImages, "], got ",
                     representatives));
  }
  PMF_RETURN_IF_ERROR(CheckDistances(threshold_distances_m));
  PMF_RETURN_IF_ERROR(
      core::CheckPositive("appearance model", "model_distance_m", model_distance_m));
  return match.Validate();
}

core::StatusOr<AppearanceModel> AppearanceModel::Build(std::span<const TurnFrame> turn,
                                                       const AppearanceModelConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  if (turn.empty()) return absl::InvalidArgumentError("the turn has no frames");
  const std::vector<int> picked = PickFrames(static_cast<int>(turn.size()), config.model_images);
  try {
    AppearanceModel model;
    model.config_ = config;
    model.turn_frames_ = static_cast<int>(turn.size());
    PMF_ASSIGN_OR_RETURN(model.images_, ModelImages(turn, picked, config));
    PMF_ASSIGN_OR_RETURN(std::vector<Features> sequence, SecondSequence(turn, picked, config));
    const bool self = sequence.empty();  // every frame is a model image
    if (self) {
      for (const ModelImage& image : model.images_) sequence.push_back(image.features);
    }
    PMF_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> matches,
                         MatchMatrix(model.images_, sequence, config.match, self));
    model.representatives_ = SelectRepresentatives(matches, config.representatives);
    return model;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("building the appearance model failed: ", e.what()));
  }
}

double AppearanceModel::Threshold(int index, double distance_m) const {
  if (index < 0 || index >= size()) return 0.0;
  return images_[index].threshold.Threshold(distance_m);
}

int AppearanceModel::Neighbour(int index, int step) const {
  const int n = size();
  if (n == 0) return -1;
  return ((index + step) % n + n) % n;
}

}  // namespace pmf::target_id
