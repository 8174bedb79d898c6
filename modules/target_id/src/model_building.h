// The steps of building an appearance model that AppearanceModel::Build and
// TurnBuilder share (paper 000 sections 3.2-3.4.1): which turn frames become
// model images, their threshold curves, and eq. 2's match matrix. Internal
// to modules/target_id.
#pragma once

#include <vector>

#include "pmf/core/status.h"
#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/sift_matcher.h"
#include "pmf/target_id/threshold_curve.h"
#include "region.h"

namespace pmf::target_id {

// `count` of `frames` indices at regular intervals, the first one 0 (paper
// 3.2 step 2); all of them when there are no more than `count`.
std::vector<int> PickFrames(int frames, int count);

// Paper 3.3: the model image shrunk by model_distance / d stands in for the
// person at d; its matches against the model image are the prediction.
core::StatusOr<ThresholdCurve> SimulateCurve(const Region& region, const Features& features,
                                             const AppearanceModelConfig& config);

// m_ij of eq. 2. With `skip_diagonal` (the second sequence is the model
// images themselves) an image's match with itself counts 0.
core::StatusOr<std::vector<std::vector<int>>> MatchMatrix(const std::vector<ModelImage>& images,
                                                          const std::vector<Features>& sequence,
                                                          const MatchConfig& config,
                                                          bool skip_diagonal);

}  // namespace pmf::target_id
