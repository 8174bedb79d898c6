// A recorded turn on disk, the layout `pmf target create NAME DIR` and
// examples/python/follow_target.py --register read (docs/following.md,
// "Recording a turn"): colour frames <stem>.png in name order, each with
// <stem>.depth.png, a 16-bit one-channel PNG of millimetres (0 = no depth)
// registered pixel for pixel to the colour frame.
#pragma once

#include <filesystem>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::tools {

// Writes <stem>.png and <stem>.depth.png. depth_m: CV_32FC1 [m], the colour
// frame's size; 0, negative or NaN = unknown; beyond 65.535 m is clamped.
core::Status WriteTurnFrame(const std::filesystem::path& stem, const cv::Mat& bgr,
                            const cv::Mat& depth_m);

// An 8-bit BGR image; NOT_FOUND / INVALID_ARGUMENT naming the file.
core::StatusOr<cv::Mat> ReadImage(const std::filesystem::path& path);

// The image files (*.png, *.jpg, *.jpeg, but no *.depth.png) of `dir` in name
// order; NOT_FOUND naming the folder when it cannot be listed or has none.
core::StatusOr<std::vector<std::filesystem::path>> ImageFiles(const std::filesystem::path& dir);

// The n-th image of left_dir with the n-th of right_dir (ImageFiles order);
// INVALID_ARGUMENT naming both folders when their counts differ.
core::StatusOr<std::vector<std::pair<std::filesystem::path, std::filesystem::path>>> ImagePairs(
    const std::filesystem::path& left_dir, const std::filesystem::path& right_dir);

// Creates `dir` (and its parents); FAILED_PRECONDITION naming it when that
// fails, e.g. a file of that name exists.
core::Status MakeFolder(const std::filesystem::path& dir);

}  // namespace pmf::tools
