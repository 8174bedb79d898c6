// A frame's depth in metres, registered to its colour image, and the camera
// it was taken with: from a depth map the robot sends, or by SGBM from a
// rectified stereo pair (stereo_depth.h). Wire formats are the server's
// business; this takes their bytes and numbers.
#pragma once

#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/follow/person_depth.h"
#include "pmf/follow/stereo_depth.h"

namespace pmf::follow {

struct FrameDepth {
  cv::Mat depth_m;  // CV_32F [m], the colour image's size; 0 = unknown
  // From the request's stereo calibration when it has one; else a pinhole
  // guess from the image size (GuessCamera).
  CameraIntrinsics camera;
};

// Without a calibration: a 60 degree horizontal field of view, about what
// stereo heads of paper 000's kind (f = 2.5 mm on a 1/3" sensor) have. Only
// the bearing depends on it, not the distance.
CameraIntrinsics GuessCamera(const cv::Size& image_size);

// A rectified pair's calibration as a client states it.
struct StereoPairCalibration {
  double focal_length_px = 0;  // [px]
  double baseline_m = 0;       // [m]
  double cx = 0, cy = 0;       // [px] principal point
};

// INVALID_ARGUMENT (naming `depth.stereo`) unless the focal length and
// baseline are positive and the principal point lies inside the image.
core::StatusOr<CameraIntrinsics> StereoCamera(const StereoPairCalibration& stereo,
                                              const cv::Size& image_size);

enum class DepthMapFormat { kUint16Millimetres, kFloat32Metres };

// INVALID_ARGUMENT unless a `width` x `height` depth map is the colour
// image's size; RESOURCE_EXHAUSTED over `limits`. DepthFromMap checks this
// first; a reader of a format it does not know checks it before saying so.
core::Status CheckDepthMapShape(int width, int height, const cv::Size& image_size,
                                const core::ImageLimits& limits);

// A depth map of `width` x `height` pixels in `format` (little-endian) ->
// CV_32F metres, NaN, infinities and negatives as 0 ("no depth").
// CheckDepthMapShape's errors, then INVALID_ARGUMENT unless the byte count
// fits the format.
core::StatusOr<cv::Mat> DepthFromMap(std::span<const std::uint8_t> data, int width, int height,
                                     DepthMapFormat format, const cv::Size& image_size,
                                     const core::ImageLimits& limits);

// Depth of the left image from a rectified pair (SGBM, stereo_depth.h).
// INVALID_ARGUMENT when the two differ in size.
core::StatusOr<cv::Mat> DepthFromPair(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                      const CameraIntrinsics& camera, double baseline_m,
                                      const StereoDepthConfig& config);

}  // namespace pmf::follow
