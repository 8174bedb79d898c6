#include "pmf/target_id/identifier.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "pmf/core/config_checks.h"
#include "region.h"

namespace pmf::target_id {
namespace {

// Far beyond the paper's one; a typo like 1e9 would match every image.
constexpr int kMaxNeighbours = 100;

core::Status CheckCandidates(std::span<const Candidate> candidates) {
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double d = candidates[i].distance_m;
    if (!(std::isfinite(d) && d > 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("candidate ", i, ": distance_m must be finite and > 0, got ", d));
    }
  }
  return absl::OkStatus();
}

// Cuts every candidate before any matching, so a bad one fails the call
// without half a frame's work.
core::StatusOr<std::vector<Region>> CutCandidates(const cv::Mat& bgr, const cv::Mat& depth_m,
                                                  std::span<const Candidate> candidates,
                                                  double tolerance_m) {
  std::vector<Region> regions;
  regions.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    auto region = CutRegion(bgr, depth_m, candidates[i].box, candidates[i].distance_m, tolerance_m);
    if (!region.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("candidate ", i, ": ", region.status().message()));
    }
    regions.push_back(*std::move(region));
  }
  return regions;
}

// Highest score >= 1 (eq. 3); ties go to the earlier candidate.
int ChooseTarget(const std::vector<CandidateScore>& scores) {
  int target = -1;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (scores[i].score >= 1.0 && (target < 0 || scores[i].score > scores[target].score)) {
      target = static_cast<int>(i);
    }
  }
  return target;
}

// The better of two partial searches, with both searches' image counts.
CandidateScore Merge(const CandidateScore& a, const CandidateScore& b) {
  CandidateScore best = (b.model_image >= 0 && (a.model_image < 0 || b.score > a.score)) ? b : a;
  best.model_images_tried = a.model_images_tried + b.model_images_tried;
  return best;
}

}  // namespace

core::Status IdentifierConfig::Validate() const {
  if (neighbours < 0 || neighbours > kMaxNeighbours) {
    return absl::InvalidArgumentError(absl::StrCat("identifier neighbours must be in [0, ",
                                                   kMaxNeighbours, "], got ", neighbours));
  }
  PMF_RETURN_IF_ERROR(core::CheckPositive("identifier", "colour_veto_de", colour_veto_de));
  PMF_RETURN_IF_ERROR(core::CheckPositive("identifier", "colour_match_de", colour_match_de));
  if (!(colour_weight >= 0.0 && colour_weight < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("identifier colour_weight must be in [0, 1) (colour alone is no target), got ",
                     colour_weight));
  }
  return absl::OkStatus();
}

namespace {

// score: SIFT's; becomes the fused score (identifier.h).
void FuseClothing(const ClothingSignature& model, const ClothingSignature& candidate,
                  const IdentifierConfig& config, CandidateScore* score) {
  score->sift_score = score->score;
  score->clothing_distance = ClothingDistance(model, candidate);
  if (!score->clothing_distance) return;
  const double distance = *score->clothing_distance;
  if (distance > config.colour_veto_de) {
    score->score = 0.0;
    return;
  }
  score->score += config.colour_weight * std::max(0.0, 1.0 - distance / config.colour_match_de);
}

}  // namespace

Identifier::Identifier(std::shared_ptr<const AppearanceModel> model, IdentifierConfig config)
    : model_(std::move(model)), config_(config) {}

std::vector<int> Identifier::AroundImage(int image) const {
  std::vector<int> images = {image};
  for (int step = 1; step <= config_.neighbours; ++step) {
    images.push_back(model_->Neighbour(image, -step));
    images.push_back(model_->Neighbour(image, step));
  }
  return images;
}

core::StatusOr<CandidateScore> Identifier::MatchImages(const Features& features, double distance_m,
                                                       const std::vector<int>& images,
                                                       std::vector<bool>* tried) const {
  CandidateScore best;
  for (int image : images) {
    if ((*tried)[image]) continue;  // neighbours overlap on small models
    (*tried)[image] = true;
    ++best.model_images_tried;
    PMF_ASSIGN_OR_RETURN(const MatchCount count, CountMatches(model_->image(image).features,
                                                              features, model_->config().match));
    const double threshold = model_->Threshold(image, distance_m);
    const double score = threshold > 0.0 ? count.inliers / threshold : 0.0;
    if (best.model_image < 0 || score > best.score) {
      best.score = score;
      best.inliers = count.inliers;
      best.model_image = image;
    }
  }
  return best;
}

core::StatusOr<CandidateScore> Identifier::ScoreCandidate(const Features& features,
                                                          double distance_m) const {
  std::vector<bool> tried(model_->size(), false);
  if (config_.use_memory && previous_image_ >= 0 && previous_image_ < model_->size()) {
    return MatchImages(features, distance_m, AroundImage(previous_image_), &tried);
  }
  PMF_ASSIGN_OR_RETURN(const CandidateScore rough,
                       MatchImages(features, distance_m, model_->representatives(), &tried));
  if (rough.model_image < 0) return rough;
  PMF_ASSIGN_OR_RETURN(const CandidateScore fine,
                       MatchImages(features, distance_m, AroundImage(rough.model_image), &tried));
  return Merge(rough, fine);
}

core::StatusOr<IdentifyResult> Identifier::Identify(const cv::Mat& bgr, const cv::Mat& depth_m,
                                                    std::span<const Candidate> candidates,
                                                    const std::function<bool()>& should_stop) {
  if (model_ == nullptr || model_->size() == 0) {
    return absl::FailedPreconditionError("identifier has no appearance model");
  }
  PMF_RETURN_IF_ERROR(config_.Validate());
  PMF_RETURN_IF_ERROR(CheckImages(bgr, depth_m));
  PMF_RETURN_IF_ERROR(CheckCandidates(candidates));
  IdentifyResult result;
  try {
    PMF_ASSIGN_OR_RETURN(
        const std::vector<Region> regions,
        CutCandidates(bgr, depth_m, candidates, model_->config().foreground_tolerance_m));
    for (std::size_t i = 0; i < regions.size(); ++i) {
      if (should_stop && should_stop()) {
        return absl::DeadlineExceededError(absl::StrCat("identification stopped after ", i, " of ",
                                                        regions.size(), " candidates"));
      }
      PMF_ASSIGN_OR_RETURN(
          const Features features,
          ExtractFeatures(regions[i].gray, regions[i].mask, model_->config().match));
      PMF_ASSIGN_OR_RETURN(CandidateScore score,
                           ScoreCandidate(features, candidates[i].distance_m));
      FuseClothing(model_->clothing(), candidates[i].clothing, config_, &score);
      result.model_images_tried += score.model_images_tried;
      result.scores.push_back(score);
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("identification failed: ", e.what()));
  }
  result.target = ChooseTarget(result.scores);
  previous_image_ = result.target >= 0 ? result.scores[result.target].model_image : -1;
  return result;
}

}  // namespace pmf::target_id
