// The second look at small people (pose/small_people.h) on a stream: one
// network pass a frame (12-13 ms on a vtest frame, as much as the whole-frame
// pass) whose answer, a walker's posture, holds for many frames. It runs when
// one of the frame's small people needs it (new to the stream, last looked at
// ReuseConfig::second_look_every_frames ago, or whole-frame keypoints that
// moved since) and then takes all of them, since a pass costs the same for
// one crop as for three. Otherwise each small person gets the last look's
// keypoints and box, moved as their whole-frame keypoints moved since, and
// its posture (PersonAnalysis::second_look_age_ms). Not this frame's
// whole-frame keypoints: their folded legs put the person's position metres
// off, and the tracker then saw a person jump between a look's frames and
// the others (vtest: tracks consistent with the full mode's on 142 of 233
// people).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/posture.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/pose/movenet.h"
#include "pmf/pose/small_people.h"

namespace pmf::pipeline {

// Mean distance, in box heights, between the keypoints confident (score >=
// `min_score`) on both `then` and `now`, each measured from its own box's
// top-left corner: how much the body changed shape or size, not where it went.
// 0 when no keypoint is confident on both.
double KeypointChange(const core::Person& then, const core::Person& now, float min_score);

// The look's person `last.looked` moved by how the whole-frame keypoints
// moved from `last.whole_frame` to `now`: the mean shift of the upper body's
// keypoints confident on both (head, shoulders, arms, hips: steadier than a
// walker's legs), else of the boxes' top centres.
core::Person MovedLook(const SecondLook& last, const core::Person& now, float min_score);

// Whether the person seen as `now` by the whole-frame pass needs a second
// look, given the last one at them (nullopt: none).
bool NeedsSecondLook(const std::optional<SecondLook>& last, const core::Person& now,
                     const ReuseConfig& config, float min_score);

// What the second look did on a frame, per person of the frame.
struct SecondLookResult {
  // Set for a small person whose look was skipped: the look carried (their
  // person is MovedLook of it).
  std::vector<std::optional<SecondLook>> carried;
  // Per person, whether this frame's pass found them afresh (their keypoints
  // and box are this frame's look); all false when no pass ran.
  std::vector<bool> found;
};

// The second look on `people` (the whole-frame pass's on `bgr`, replaced in
// place by what the look finds). `memory` null or `recompute_all`: every
// small person is looked at, as for a one-off image; the memory (when there
// is one) learns the frame's looks either way.
core::StatusOr<SecondLookResult> RunSecondLook(pose::MoveNetDetector& detector, const cv::Mat& bgr,
                                               const pose::SmallPeopleConfig& config,
                                               const geometry::PostureConfig& posture,
                                               StreamMemory* memory, bool recompute_all,
                                               std::int64_t now_ms,
                                               std::vector<core::Person>& people);

}  // namespace pmf::pipeline
