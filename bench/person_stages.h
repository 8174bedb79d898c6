// What the per-person stages (position, posture, gestures, clothing colours)
// cost, timed one person at a time on people the real pose model found in the
// real photos; and what the second look at small people costs per frame.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "bench_stats.h"
#include "pmf/pose/movenet.h"

namespace pmf::bench {

struct PersonStageCosts {
  int people = 0;  // people timed per run
  // social: body height + attention from the posture and position already
  // computed (what FEATURE_SOCIAL adds to a frame that asks for both).
  Summary position, posture, gestures, clothing, social, all;  // [ms] per person
};

// Detects the people of each image once, then times each stage `runs` times per person.
PersonStageCosts TimePersonStages(pose::MoveNetDetector& detector,
                                  const std::vector<cv::Mat>& images, int runs);

// [ms] per frame of pose::LookAgainAtSmallPeople (default config) on frames
// that have small people; `frames_with_small_people` says how many had one.
Summary TimeSmallPeopleLook(pose::MoveNetDetector& detector, const std::vector<cv::Mat>& frames,
                            int runs, int* frames_with_small_people);

}  // namespace pmf::bench
