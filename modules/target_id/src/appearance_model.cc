#include "pmf/target_id/appearance_model.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "pmf/core/config_checks.h"
#include "pmf/target_id/turn_builder.h"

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

// The whole turn through the incremental builder, so a turn given at once and
// one streamed frame by frame (the server's CreateTargetModel) make the same
// model.
core::StatusOr<AppearanceModel> AppearanceModel::Build(std::span<const TurnFrame> turn,
                                                       const AppearanceModelConfig& config) {
  PMF_ASSIGN_OR_RETURN(TurnBuilder builder, TurnBuilder::Create(config));
  for (const TurnFrame& frame : turn) PMF_RETURN_IF_ERROR(builder.Add(frame));
  return std::move(builder).Finish();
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
