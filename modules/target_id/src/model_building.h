// The steps of building an appearance model that AppearanceModel::Build and
// TurnBuilder share (paper 000 sections 3.2-3.4.1): which turn frames become
// model images, their threshold curves, and eq. 2's match matrix. Internal
// to modules/target_id.
#pragma once

#include <optional>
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

// Keypoints found on a model image before the survivors are chosen: all of
// a 1280x960 torso at 1 m (~1000-1500 with OpenCV's defaults), bounded so a
// busy pattern cannot make the build quadratic.
inline constexpr int kModelKeypointPool = 2000;

// The model image of a turn frame's region (paper 3.2-3.3): its features,
// the max_features that survive the distance (appearance_model.h), and the
// threshold curve those predict. nullopt when the region has fewer than
// min_features keypoints (paper 3.2 step 4).
core::StatusOr<std::optional<ModelImage>> MakeModelImage(const Region& region, int turn_frame,
                                                         const AppearanceModelConfig& config);

// m_ij of eq. 2. With `skip_diagonal` (the second sequence is the model
// images themselves) an image's match with itself counts 0.
core::StatusOr<std::vector<std::vector<int>>> MatchMatrix(const std::vector<ModelImage>& images,
                                                          const std::vector<Features>& sequence,
                                                          const MatchConfig& config,
                                                          bool skip_diagonal);

}  // namespace pmf::target_id
