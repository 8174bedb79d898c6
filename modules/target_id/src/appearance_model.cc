#include "pmf/target_id/appearance_model.h"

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

core::StatusOr<Features> FrameFeatures(std::span<const TurnFrame> turn, int index,
                                       const AppearanceModelConfig& config, Region* region) {
  const TurnFrame& frame = turn[index];
  auto cut = CutRegion(frame.bgr, frame.depth_m, frame.box, config.foreground_depth_m,
                       config.foreground_tolerance_m);
  if (!cut.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("turn frame ", index, ": ", cut.status().message()));
  }
  *region = *std::move(cut);
  return ExtractFeatures(region->gray, region->mask, config.match);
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
    Region region;
    PMF_ASSIGN_OR_RETURN(Features features, FrameFeatures(turn, f, config, &region));
    sequence.push_back(std::move(features));
  }
  return sequence;
}

core::StatusOr<std::vector<ModelImage>> ModelImages(std::span<const TurnFrame> turn,
                                                    const std::vector<int>& picked,
                                                    const AppearanceModelConfig& config) {
  std::vector<ModelImage> images;
  for (int f : picked) {
    Region region;
    PMF_ASSIGN_OR_RETURN(Features features, FrameFeatures(turn, f, config, &region));
    if (features.size() < config.min_features) continue;  // paper 3.2 step 4
    ModelImage image;
    image.turn_frame = f;
    image.size = region.gray.size();
    PMF_ASSIGN_OR_RETURN(image.threshold, SimulateCurve(region, features, config));
    image.features = std::move(features);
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
