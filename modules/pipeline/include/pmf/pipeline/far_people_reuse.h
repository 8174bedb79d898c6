// The far-people tiles (pose/far_people.h) on a stream: two network passes a
// frame, ~12 of a vtest.avi frame's ~35 ms, for people the whole-frame pass
// misses. They run on every ReuseConfig::far_people_every_frames frames; on
// the frames between, the people the last tile pass added are carried where
// it found them (merged as the tiles' own are: not when the whole-frame pass
// now finds them), and the second look, when it runs, finds them afresh in a
// crop around that box. A one-off image (no memory) or a full recompute runs
// the tiles.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/pose/far_people.h"
#include "pmf/pose/movenet.h"

namespace pmf::pipeline {

struct FarPeopleResult {
  // Per person of the frame after the call: set for a tile person carried
  // from an earlier frame, [ms] stream time of the tile pass that found them.
  std::vector<std::optional<std::int64_t>> carried_from_ms;
};

// Adds to `people` (the whole-frame pass's on `bgr`) the far people: found
// by the tiles, or carried from `memory`'s last tile pass when one is due
// to be carried (StreamMemory::FarPeopleToCarry). `memory` null or
// `recompute_all`: the tiles run; the memory (when there is one) learns
// what they found either way.
core::StatusOr<FarPeopleResult> AddFarPeople(pose::MoveNetDetector& detector, const cv::Mat& bgr,
                                             const pose::FarPeopleConfig& config,
                                             StreamMemory* memory, bool recompute_all,
                                             std::int64_t now_ms,
                                             std::vector<core::Person>& people);

}  // namespace pmf::pipeline
