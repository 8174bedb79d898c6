// What the far-people pass (pose/far_people.h) adds to a frame: the pass
// itself per frame, beside the whole-frame pose pass it follows, on the same
// frames of opencv's vtest.avi (768x576, walkers 50-150 px tall).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "bench_stats.h"
#include "pmf/pose/far_people.h"
#include "pmf/pose/movenet.h"

namespace pmf::bench {

struct FarPeopleCosts {
  Summary whole_frame;  // [ms] per frame: MoveNetDetector::Detect on the frame
  Summary far_pass;     // [ms] per frame: FindFarPeople after it
  int tiles = 0;        // tiles per frame (forward passes of the far pass)
  int frames = 0;       // frames timed
  int added = 0;        // people the far pass added over those frames (first run)
};

// Times both `runs` times per frame, alternating, with `config`.
FarPeopleCosts TimeFarPeople(pose::MoveNetDetector& detector, const std::vector<cv::Mat>& frames,
                             const pose::FarPeopleConfig& config, int runs);

}  // namespace pmf::bench
