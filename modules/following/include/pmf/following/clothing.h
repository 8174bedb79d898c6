// The clothing colours the identifier fuses with SIFT (target_id/
// clothing_signature.h), taken from the pipeline's clothing stage: the shirt
// and trouser regions its pose keypoints place, and their dominant colours.
#pragma once

#include <chrono>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/target_id/clothing_signature.h"

namespace pmf::following {

// A person the pose stage found, with their clothing colours (empty when the
// regions were not seen).
struct SeenPerson {
  core::Box box;  // [px]
  target_id::ClothingSignature clothing;
};

// The analysis' shirt and trouser colours as the identifier compares them.
target_id::ClothingSignature SignatureOf(const pipeline::PersonAnalysis& person);

// What following runs of the pipeline: the pose stage and the clothing stage
// (pipeline::Features::PoseOnly plus clothing).
pipeline::Features FollowingFeatures();

// The people in `bgr`: pose and the clothing stage only (no position,
// posture, gestures, face or social cues: following needs none of them).
// DEADLINE_EXCEEDED past `deadline` (checked between stages).
core::StatusOr<std::vector<SeenPerson>> FindPeople(
    pipeline::Pipeline& pipeline, const cv::Mat& bgr,
    std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt);

// The clothing of the person in `people` whose box overlaps `box` most
// (intersection over union >= kSamePersonIou); empty when none does. For
// Identify, whose boxes come from the client.
inline constexpr double kSamePersonIou = 0.3;
target_id::ClothingSignature ClothingInBox(std::span<const SeenPerson> people,
                                           const core::Box& box);

}  // namespace pmf::following
