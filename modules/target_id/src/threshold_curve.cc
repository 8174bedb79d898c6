#include "pmf/target_id/threshold_curve.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::target_id {
namespace {

core::Status CheckSamples(const std::vector<double>& distances_m,
                          const std::vector<double>& predicted) {
  if (distances_m.empty() || distances_m.size() != predicted.size()) {
    return absl::InvalidArgumentError(absl::StrCat("threshold curve needs one prediction per ",
                                                   "distance, got ", predicted.size(), " for ",
                                                   distances_m.size(), " distances"));
  }
  for (std::size_t i = 0; i < distances_m.size(); ++i) {
    if (!(std::isfinite(distances_m[i]) && distances_m[i] > 0.0) ||
        (i > 0 && !(distances_m[i] > distances_m[i - 1]))) {
      return absl::InvalidArgumentError(
          "threshold curve distances must be finite, > 0 and strictly increasing");
    }
    if (!(std::isfinite(predicted[i]) && predicted[i] >= 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("threshold curve prediction must be >= 0, got ", predicted[i]));
    }
  }
  return absl::OkStatus();
}

}  // namespace

core::StatusOr<ThresholdCurve> ThresholdCurve::Create(std::vector<double> distances_m,
                                                      std::vector<double> predicted,
                                                      double fraction, double floor) {
  PMF_RETURN_IF_ERROR(CheckSamples(distances_m, predicted));
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("threshold fraction must be in (0, 1], got ", fraction));
  }
  if (!(std::isfinite(floor) && floor >= 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat("threshold floor must be >= 0, got ", floor));
  }
  ThresholdCurve curve;
  curve.distances_m_ = std::move(distances_m);
  curve.predicted_ = std::move(predicted);
  curve.fraction_ = fraction;
  curve.floor_ = floor;
  return curve;
}

double ThresholdCurve::Predicted(double distance_m) const {
  if (distances_m_.empty()) return 0.0;
  if (!(distance_m > distances_m_.front())) return predicted_.front();  // also NaN
  if (distance_m >= distances_m_.back()) return predicted_.back();
  const auto upper = std::upper_bound(distances_m_.begin(), distances_m_.end(), distance_m);
  const std::size_t hi = static_cast<std::size_t>(upper - distances_m_.begin());
  const std::size_t lo = hi - 1;
  const double t = (distance_m - distances_m_[lo]) / (distances_m_[hi] - distances_m_[lo]);
  return predicted_[lo] + t * (predicted_[hi] - predicted_[lo]);
}

double ThresholdCurve::Threshold(double distance_m) const {
  return std::max(floor_, fraction_ * Predicted(distance_m));
}

}  // namespace pmf::target_id
