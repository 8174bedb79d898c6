// pmf.v1 depth (following.proto's DepthSource) -> follow::FrameDepth: the
// depth map in metres registered to the colour image, and its camera.
#pragma once

#include <opencv2/core.hpp>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/follow/frame_depth.h"
#include "pmf/follow/stereo_depth.h"
#include "pmf/v1/following.pb.h"

namespace pmf::server {

// A depth map (uint16 mm or float32 m) must have the colour image's size; a
// right image needs `stereo` (focal length, baseline, principal point of the
// rectified pair) and the left image's size, and gets depth by SGBM.
// INVALID_ARGUMENT names the field that is wrong; RESOURCE_EXHAUSTED over
// `limits`.
core::StatusOr<follow::FrameDepth> DepthFromSource(const pmf::v1::DepthSource& source,
                                                   const cv::Mat& left_bgr,
                                                   const follow::StereoDepthConfig& stereo_config,
                                                   const core::ImageLimits& limits);

}  // namespace pmf::server
