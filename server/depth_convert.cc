#include "server/depth_convert.h"

#include <cmath>
#include <cstring>
#include <string>

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "server/proto_convert.h"

namespace pmf::server {
namespace {

// Without a calibration: a 60 degree horizontal field of view, about what
// stereo heads of the paper's kind (f = 2.5 mm on a 1/3" sensor) have. Only
// the bearing depends on it, not the distance.
constexpr double kDefaultHorizontalFovRad = 60.0 * M_PI / 180.0;

follow::CameraIntrinsics GuessCamera(const cv::Size& size) {
  const double fx = 0.5 * size.width / std::tan(0.5 * kDefaultHorizontalFovRad);
  return {fx, fx, 0.5 * (size.width - 1), 0.5 * (size.height - 1)};
}

core::StatusOr<follow::CameraIntrinsics> CameraFromProto(const pmf::v1::StereoCalibration& stereo,
                                                         const cv::Size& size) {
  if (!(stereo.focal_length_px() > 0) || !std::isfinite(stereo.focal_length_px()) ||
      !(stereo.baseline_m() > 0) || !std::isfinite(stereo.baseline_m())) {
    return absl::InvalidArgumentError(
        "depth.stereo: focal_length_px and baseline_m must be positive with a right image");
  }
  if (!std::isfinite(stereo.cx()) || !std::isfinite(stereo.cy()) || stereo.cx() < 0 ||
      stereo.cy() < 0 || stereo.cx() >= size.width || stereo.cy() >= size.height) {
    return absl::InvalidArgumentError(absl::StrCat("depth.stereo: principal point (", stereo.cx(),
                                                   ", ", stereo.cy(), ") outside the ", size.width,
                                                   "x", size.height, " image"));
  }
  return follow::CameraIntrinsics{stereo.focal_length_px(), stereo.focal_length_px(), stereo.cx(),
                                  stereo.cy()};
}

core::StatusOr<cv::Mat> DepthFromMap(const pmf::v1::DepthImage& map, const cv::Size& size,
                                     const core::ImageLimits& limits) {
  if (map.width() != size.width || map.height() != size.height) {
    return absl::InvalidArgumentError(absl::StrCat("depth.depth is ", map.width(), "x",
                                                   map.height(), ", the image ", size.width, "x",
                                                   size.height, ": it must be registered to it"));
  }
  if (std::int64_t{map.width()} * map.height() > limits.max_pixels) {
    return absl::ResourceExhaustedError("depth.depth has more pixels than the server accepts");
  }
  const std::size_t pixels = std::size_t(map.width()) * std::size_t(map.height());
  cv::Mat depth_m(size, CV_32F);
  switch (map.format()) {
    case pmf::v1::DEPTH_FORMAT_UINT16_MM: {
      if (map.data().size() != pixels * 2) {
        return absl::InvalidArgumentError(absl::StrCat("depth.depth.data has ", map.data().size(),
                                                       " bytes, UINT16_MM needs ", pixels * 2));
      }
      cv::Mat mm(size, CV_16U);
      std::memcpy(mm.data, map.data().data(), pixels * 2);  // little-endian host
      mm.convertTo(depth_m, CV_32F, 1e-3);
      return depth_m;
    }
    case pmf::v1::DEPTH_FORMAT_FLOAT32_M: {
      if (map.data().size() != pixels * 4) {
        return absl::InvalidArgumentError(absl::StrCat("depth.depth.data has ", map.data().size(),
                                                       " bytes, FLOAT32_M needs ", pixels * 4));
      }
      std::memcpy(depth_m.data, map.data().data(), pixels * 4);
      // NaN, infinities and negatives mean "no depth": 0, as everywhere else.
      depth_m.forEach<float>([](float& d, const int*) {
        if (!std::isfinite(d) || d < 0) d = 0.0f;
      });
      return depth_m;
    }
    default:
      return absl::InvalidArgumentError("depth.depth.format must be UINT16_MM or FLOAT32_M");
  }
}

core::StatusOr<cv::Mat> DepthFromPair(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                      const follow::CameraIntrinsics& camera, double baseline_m,
                                      const follow::StereoDepthConfig& config) {
  if (right_bgr.size() != left_bgr.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "depth.right_image is ", right_bgr.cols, "x", right_bgr.rows, ", the left image ",
        left_bgr.cols, "x", left_bgr.rows, ": a rectified pair has one size"));
  }
  PMF_ASSIGN_OR_RETURN(const cv::Mat disparity,
                       follow::StereoDepth::ComputeDisparity(left_bgr, right_bgr, config));
  return follow::DisparityToDepth(disparity, camera.fx, baseline_m);
}

}  // namespace

core::StatusOr<FrameDepth> DepthFromSource(const pmf::v1::DepthSource& source,
                                           const cv::Mat& left_bgr,
                                           const follow::StereoDepthConfig& stereo_config,
                                           const core::ImageLimits& limits) {
  FrameDepth frame;
  const cv::Size size = left_bgr.size();
  frame.camera = GuessCamera(size);
  switch (source.source_case()) {
    case pmf::v1::DepthSource::kDepth: {
      if (source.has_stereo()) {
        PMF_ASSIGN_OR_RETURN(frame.camera, CameraFromProto(source.stereo(), size));
      }
      PMF_ASSIGN_OR_RETURN(frame.depth_m, DepthFromMap(source.depth(), size, limits));
      return frame;
    }
    case pmf::v1::DepthSource::kRightImage: {
      PMF_ASSIGN_OR_RETURN(frame.camera, CameraFromProto(source.stereo(), size));
      PMF_ASSIGN_OR_RETURN(const cv::Mat right, ImageFromImageData(source.right_image(), limits));
      PMF_ASSIGN_OR_RETURN(
          frame.depth_m, DepthFromPair(left_bgr, right, frame.camera, source.stereo().baseline_m(),
                                       stereo_config));
      return frame;
    }
    case pmf::v1::DepthSource::SOURCE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      "depth has neither a depth map nor a right image; the person's distance needs one");
}

}  // namespace pmf::server
