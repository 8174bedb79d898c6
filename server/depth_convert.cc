#include "server/depth_convert.h"

#include <cstdint>
#include <optional>
#include <span>

#include "server/proto_convert.h"

namespace pmf::server {
namespace {

follow::StereoPairCalibration FromProto(const pmf::v1::StereoCalibration& stereo) {
  return {stereo.focal_length_px(), stereo.baseline_m(), stereo.cx(), stereo.cy()};
}

std::optional<follow::DepthMapFormat> FromProto(pmf::v1::DepthFormat format) {
  switch (format) {
    case pmf::v1::DEPTH_FORMAT_UINT16_MM:
      return follow::DepthMapFormat::kUint16Millimetres;
    case pmf::v1::DEPTH_FORMAT_FLOAT32_M:
      return follow::DepthMapFormat::kFloat32Metres;
    default:
      return std::nullopt;
  }
}

core::StatusOr<cv::Mat> DepthFromMap(const pmf::v1::DepthImage& map, const cv::Size& size,
                                     const core::ImageLimits& limits) {
  const std::optional<follow::DepthMapFormat> format = FromProto(map.format());
  if (!format) {
    // The map's size is checked first, as for a known format.
    PMF_RETURN_IF_ERROR(follow::CheckDepthMapShape(map.width(), map.height(), size, limits));
    return absl::InvalidArgumentError("depth.depth.format must be UINT16_MM or FLOAT32_M");
  }
  const std::span<const std::uint8_t> bytes(
      reinterpret_cast<const std::uint8_t*>(map.data().data()), map.data().size());
  return follow::DepthFromMap(bytes, map.width(), map.height(), *format, size, limits);
}

}  // namespace

core::StatusOr<follow::FrameDepth> DepthFromSource(const pmf::v1::DepthSource& source,
                                                   const cv::Mat& left_bgr,
                                                   const follow::StereoDepthConfig& stereo_config,
                                                   const core::ImageLimits& limits) {
  follow::FrameDepth frame;
  const cv::Size size = left_bgr.size();
  frame.camera = follow::GuessCamera(size);
  switch (source.source_case()) {
    case pmf::v1::DepthSource::kDepth: {
      if (source.has_stereo()) {
        PMF_ASSIGN_OR_RETURN(frame.camera, follow::StereoCamera(FromProto(source.stereo()), size));
      }
      PMF_ASSIGN_OR_RETURN(frame.depth_m, DepthFromMap(source.depth(), size, limits));
      return frame;
    }
    case pmf::v1::DepthSource::kRightImage: {
      PMF_ASSIGN_OR_RETURN(frame.camera, follow::StereoCamera(FromProto(source.stereo()), size));
      PMF_ASSIGN_OR_RETURN(const cv::Mat right, ImageFromImageData(source.right_image(), limits));
      PMF_ASSIGN_OR_RETURN(frame.depth_m,
                           follow::DepthFromPair(left_bgr, right, frame.camera,
                                                 source.stereo().baseline_m(), stereo_config));
      return frame;
    }
    case pmf::v1::DepthSource::SOURCE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      "depth has neither a depth map nor a right image; the person's distance needs one");
}

}  // namespace pmf::server
