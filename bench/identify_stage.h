// What SIFT target identification costs (paper 000 section 3, reference.md
// 3.8): Identifier::Identify per candidate per frame on synthetic 360-degree
// turns of the real clothing in tests/target_id/labels/appearances.txt, at
// 1.0, 1.5, 2.0 and 2.5 m (640x480 frames, noise and brightness changes),
// against the 20 ms per candidate per frame target; and building an
// appearance model from a 72-frame turn. Paper: 20 ms per model image
// matched, 120 ms per frame with one person (Core2Duo 2.66 GHz).
//
// Usage (pmf_bench.cc):
//   auto costs = TimeIdentifyStage(PMF_IDENTIFY_LABELS, core::DataDir(), /*runs=*/1);
//   if (costs.ok()) {
//     std::cout << FormatRow("identify, per candidate (target, memory)", costs->target) << "\n"
//               << FormatRow("identify, per candidate (stranger)", costs->stranger) << "\n"
//               << FormatRow("identify, SIFT on the candidate crop", costs->extract) << "\n"
//               << FormatRow("identify, match one model image", costs->match) << "\n"
//               << FormatRow("identify, build model (72-frame turn)", costs->build) << "\n";
//   }
// CMake (bench/CMakeLists.txt): add identify_stage.cc and
// ${PROJECT_SOURCE_DIR}/tests/target_id/synthetic_turn.cc to pmf-bench's
// sources, pmf::target_id and opencv_imgcodecs to its libraries,
// ${PROJECT_SOURCE_DIR}/tests/target_id to its private include directories,
// and PMF_IDENTIFY_LABELS="${PROJECT_SOURCE_DIR}/tests/target_id/labels/appearances.txt"
// to its compile definitions. Needs scripts/setup (the photos).
#pragma once

#include <filesystem>

#include "bench_stats.h"
#include "pmf/core/status.h"

namespace pmf::bench {

struct IdentifyStageCosts {
  int appearances = 0;  // labelled clothing timed
  // [ms] per Identify of one candidate: the right person with the model's
  // memory as when following (3 model images after a match).
  Summary target;
  // [ms] per Identify of one candidate: a stranger (the representatives and
  // two neighbours every frame: the most a candidate costs).
  Summary stranger;
  Summary extract;  // [ms] SIFT keypoints + descriptors on a candidate's box
  Summary match;    // [ms] one model image: ratio-test matching + RANSAC
  Summary build;    // [ms] AppearanceModel::Build per 72-frame turn (once per appearance)
};

// Builds every labelled appearance's model once (timed), then runs each
// model over its own and the next appearance's test turns at the four
// distances, `runs` times.
core::StatusOr<IdentifyStageCosts> TimeIdentifyStage(const std::filesystem::path& labels,
                                                     const std::filesystem::path& data_dir,
                                                     int runs);

}  // namespace pmf::bench
