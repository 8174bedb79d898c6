#include "stereo_turn.h"

#include <memory>
#include <string>

#include "pmf/follow/stereo_calibration.h"
#include "pmf/follow/stereo_depth.h"
#include "turn_dir.h"

namespace pmf::tools {
namespace fs = std::filesystem;

namespace {

// `status` with `context` in front of its message ("left/frame100.png: ...").
core::Status In(const std::string& context, const core::Status& status) {
  return core::Status(status.code(), context + ": " + std::string(status.message()));
}

// One pair -> out_dir/<stem>.{png,depth.png}; returns the share of pixels with depth.
core::StatusOr<double> ConvertPair(const follow::StereoDepth& stereo, const fs::path& left_file,
                                   const fs::path& right_file, const fs::path& out_dir) {
  PMF_ASSIGN_OR_RETURN(cv::Mat left, ReadImage(left_file));
  PMF_ASSIGN_OR_RETURN(cv::Mat right, ReadImage(right_file));
  auto rectified = stereo.Rectify(left, right);
  if (!rectified.ok()) return In(left_file.string(), rectified.status());
  auto depth_m = stereo.Depth(left, right);
  if (!depth_m.ok()) return In(left_file.string(), depth_m.status());
  PMF_RETURN_IF_ERROR(WriteTurnFrame(out_dir / left_file.stem(), rectified->left, *depth_m));
  return static_cast<double>(cv::countNonZero(*depth_m > 0.0f)) /
         static_cast<double>(depth_m->total());
}

}  // namespace

core::StatusOr<StereoTurnSummary> ConvertStereoTurn(const fs::path& calibration_file,
                                                    const fs::path& left_dir,
                                                    const fs::path& right_dir,
                                                    const fs::path& out_dir) {
  // Load's errors name the file.
  PMF_ASSIGN_OR_RETURN(const follow::StereoCalibration calibration,
                       follow::StereoCalibration::Load(calibration_file));
  auto stereo = follow::StereoDepth::Create(calibration, follow::StereoDepthConfig{});
  if (!stereo.ok()) return In(calibration_file.string(), stereo.status());
  PMF_ASSIGN_OR_RETURN(const auto pairs, ImagePairs(left_dir, right_dir));
  PMF_RETURN_IF_ERROR(MakeFolder(out_dir));
  StereoTurnSummary summary;
  double known = 0.0;
  for (const auto& [left, right] : pairs) {
    PMF_ASSIGN_OR_RETURN(const double share, ConvertPair(**stereo, left, right, out_dir));
    known += share;
    ++summary.frames;
  }
  summary.known_depth_share = known / summary.frames;
  return summary;
}

}  // namespace pmf::tools
