// One model image's distance-dependent threshold (paper 000 section 3.3,
// Fig. 13; reference.md 3.8): the match count predicted at each sampled
// distance by matching the model image against itself shrunk by
// model_distance / d, and threshold(d) = fraction x predicted(d).
#pragma once

#include <vector>

#include "pmf/core/status.h"

namespace pmf::target_id {

class ThresholdCurve {
 public:
  ThresholdCurve() = default;

  // `distances_m` strictly increasing, finite and > 0; `predicted` one
  // non-negative match count per distance; `fraction` in (0, 1] (paper: 0.3);
  // `floor` >= 0 is the least threshold returned whatever the prediction.
  static core::StatusOr<ThresholdCurve> Create(std::vector<double> distances_m,
                                               std::vector<double> predicted, double fraction,
                                               double floor);

  // Predicted matches at `distance_m` [m]: linear between the sampled
  // distances, the end value outside them (no extrapolation).
  double Predicted(double distance_m) const;
  // max(floor, fraction x Predicted(distance_m)).
  double Threshold(double distance_m) const;

  const std::vector<double>& distances_m() const { return distances_m_; }
  const std::vector<double>& predicted() const { return predicted_; }
  double fraction() const { return fraction_; }
  double floor() const { return floor_; }

 private:
  std::vector<double> distances_m_;
  std::vector<double> predicted_;
  double fraction_ = 1.0;
  double floor_ = 0.0;
};

}  // namespace pmf::target_id
