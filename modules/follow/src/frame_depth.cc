#include "pmf/follow/frame_depth.h"

#include <cmath>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace pmf::follow {
namespace {

constexpr double kDefaultHorizontalFovRad = 60.0 * M_PI / 180.0;

}  // namespace

CameraIntrinsics GuessCamera(const cv::Size& image_size) {
  const double fx = 0.5 * image_size.width / std::tan(0.5 * kDefaultHorizontalFovRad);
  return {fx, fx, 0.5 * (image_size.width - 1), 0.5 * (image_size.height - 1)};
}

core::StatusOr<CameraIntrinsics> StereoCamera(const StereoPairCalibration& stereo,
                                              const cv::Size& image_size) {
  if (!(stereo.focal_length_px > 0) || !std::isfinite(stereo.focal_length_px) ||
      !(stereo.baseline_m > 0) || !std::isfinite(stereo.baseline_m)) {
    return absl::InvalidArgumentError(
        "depth.stereo: focal_length_px and baseline_m must be positive with a right image");
  }
  if (!std::isfinite(stereo.cx) || !std::isfinite(stereo.cy) || stereo.cx < 0 || stereo.cy < 0 ||
      stereo.cx >= image_size.width || stereo.cy >= image_size.height) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth.stereo: principal point (", stereo.cx, ", ", stereo.cy,
                     ") outside the ", image_size.width, "x", image_size.height, " image"));
  }
  return CameraIntrinsics{stereo.focal_length_px, stereo.focal_length_px, stereo.cx, stereo.cy};
}

core::Status CheckDepthMapShape(int width, int height, const cv::Size& image_size,
                                const core::ImageLimits& limits) {
  if (width != image_size.width || height != image_size.height) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth.depth is ", width, "x", height, ", the image ", image_size.width, "x",
                     image_size.height, ": it must be registered to it"));
  }
  if (std::int64_t{width} * height > limits.max_pixels) {
    return absl::ResourceExhaustedError("depth.depth has more pixels than the server accepts");
  }
  return absl::OkStatus();
}

core::StatusOr<cv::Mat> DepthFromMap(std::span<const std::uint8_t> data, int width, int height,
                                     DepthMapFormat format, const cv::Size& image_size,
                                     const core::ImageLimits& limits) {
  PMF_RETURN_IF_ERROR(CheckDepthMapShape(width, height, image_size, limits));
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  cv::Mat depth_m(image_size, CV_32F);
  switch (format) {
    case DepthMapFormat::kUint16Millimetres: {
      if (data.size() != pixels * 2) {
        return absl::InvalidArgumentError(absl::StrCat("depth.depth.data has ", data.size(),
                                                       " bytes, UINT16_MM needs ", pixels * 2));
      }
      cv::Mat mm(image_size, CV_16U);
      std::memcpy(mm.data, data.data(), pixels * 2);  // little-endian host
      mm.convertTo(depth_m, CV_32F, 1e-3);
      return depth_m;
    }
    case DepthMapFormat::kFloat32Metres: {
      if (data.size() != pixels * 4) {
        return absl::InvalidArgumentError(absl::StrCat("depth.depth.data has ", data.size(),
                                                       " bytes, FLOAT32_M needs ", pixels * 4));
      }
      std::memcpy(depth_m.data, data.data(), pixels * 4);
      depth_m.forEach<float>([](float& d, const int*) {
        if (!std::isfinite(d) || d < 0) d = 0.0f;
      });
      return depth_m;
    }
  }
  return absl::InvalidArgumentError("depth.depth.format must be UINT16_MM or FLOAT32_M");
}

core::StatusOr<cv::Mat> DepthFromPair(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                      const CameraIntrinsics& camera, double baseline_m,
                                      const StereoDepthConfig& config) {
  if (right_bgr.size() != left_bgr.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "depth.right_image is ", right_bgr.cols, "x", right_bgr.rows, ", the left image ",
        left_bgr.cols, "x", left_bgr.rows, ": a rectified pair has one size"));
  }
  PMF_ASSIGN_OR_RETURN(const cv::Mat disparity,
                       StereoDepth::ComputeDisparity(left_bgr, right_bgr, config));
  return DisparityToDepth(disparity, camera.fx, baseline_m);
}

}  // namespace pmf::follow
