// A turn recorded with a stereo rig -> a turn folder (turn_dir.h): each raw
// left/right pair is rectified with the rig's calibration and matched by SGBM
// (modules/follow StereoDepth, the server's default settings), and the
// rectified left image (grey) and its depth are written.
#pragma once

#include <filesystem>

#include "pmf/core/status.h"

namespace pmf::tools {

struct StereoTurnSummary {
  int frames = 0;
  double known_depth_share = 0.0;  // of all pixels, over all frames
};

// left_dir and right_dir hold the raw images of the pairs (ImagePairs);
// calibration_file is a StereoCalibration YAML (stereo_calibration.h).
// Writes out_dir/<left stem>.png + .depth.png per pair. Errors name the file.
core::StatusOr<StereoTurnSummary> ConvertStereoTurn(const std::filesystem::path& calibration_file,
                                                    const std::filesystem::path& left_dir,
                                                    const std::filesystem::path& right_dir,
                                                    const std::filesystem::path& out_dir);

}  // namespace pmf::tools
