// A demonstration turn from the photos scripts/setup fetched, for trying the
// wheelchair's back end on a machine without a recording (there is no real
// recorded turn with depth among the allowed downloads): the synthetic turn
// of tests/target_id/synthetic_turn.h (the real floral shirt of opencv's
// basketball1.png on a box turning through 360 degrees at 1 m, a wall photo
// 2 m behind), written three ways:
//   out/turn/frameNNN.{png,depth.png}         the turn folder itself
//   out/stereo/{left,right}/frameNNN.png      the same turn as a rectified
//       stereo pair of an ideal rig, out/stereo/calibration.yml (its
//       StereoCalibration): input for `pmf-record-turn stereo`
//   out/scene/basketball1.{png,depth.png}     the real photo, that man on the
//       right, every pixel 2 m deep; out/scene/messi5.{png,depth.png} another
//       man (the target gone), 3 m deep: frames to follow
#pragma once

#include <filesystem>

#include "pmf/core/status.h"

namespace pmf::tools {

struct DemoTurnSummary {
  int turn_frames = 0;
  int scene_frames = 0;
};

core::StatusOr<DemoTurnSummary> WriteDemoTurn(const std::filesystem::path& out_dir);

}  // namespace pmf::tools
