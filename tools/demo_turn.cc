#include "demo_turn.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/follow/stereo_calibration.h"
#include "synthetic_turn.h"
#include "turn_dir.h"

namespace pmf::tools {
namespace fs = std::filesystem;
namespace synthetic = target_id::synthetic;

namespace {

constexpr int kTurnFrames = 36;  // every 10 degrees
constexpr std::uint64_t kSeed = 3;
// The synthetic camera (synthetic_turn.h SceneConfig): 640x480, f ~ 400 px.
constexpr double kFocalPx = 400.0;
// [m] The paper's Bumblebee2 baseline (stereo_depth.h): 48 px of disparity
// at the turn's 1 m, 16 px on the wall 3 m away, within SGBM's 64.
constexpr double kBaselineM = 0.12;

// An ideal horizontal rig: both cameras the synthetic one, no distortion, the
// right one kBaselineM to the right (translation (-B, 0, 0): left -> right).
follow::StereoCalibration IdealRig(cv::Size size) {
  follow::StereoCalibration rig;
  rig.image_size = size;
  rig.camera_matrix_left = (cv::Mat_<double>(3, 3) << kFocalPx, 0, (size.width - 1) / 2.0, 0,
                            kFocalPx, (size.height - 1) / 2.0, 0, 0, 1);
  rig.camera_matrix_right = rig.camera_matrix_left.clone();
  rig.distortion_left = cv::Mat::zeros(1, 5, CV_64F);
  rig.distortion_right = cv::Mat::zeros(1, 5, CV_64F);
  rig.rotation = cv::Mat::eye(3, 3, CV_64F);
  rig.translation = (cv::Mat_<double>(3, 1) << -kBaselineM, 0, 0);
  return rig;
}

// Pixels the right camera sees but the left one did not (beside a near edge,
// and the right border) take the nearest seen pixel on their right, else on
// their left: the wall continues behind the person.
void FillUnseen(const cv::Mat& seen, cv::Mat* right) {
  for (int y = 0; y < right->rows; ++y) {
    int source = -1;
    for (int x = right->cols - 1; x >= 0; --x) {
      if (seen.at<std::uint8_t>(y, x)) {
        source = x;
      } else if (source >= 0) {
        right->at<cv::Vec3b>(y, x) = right->at<cv::Vec3b>(y, source);
      }
    }
    for (int x = 1; x < right->cols; ++x) {
      if (!seen.at<std::uint8_t>(y, x) && source < 0) {
        right->at<cv::Vec3b>(y, x) = right->at<cv::Vec3b>(y, x - 1);
      }
    }
  }
}

// The right camera's image of a scene whose depth is known at every left
// pixel: each moves disparity = f B / Z to the left, the nearest one wins.
cv::Mat RightView(const cv::Mat& left_bgr, const cv::Mat& depth_m) {
  cv::Mat right(left_bgr.size(), CV_8UC3, cv::Scalar::all(0));
  cv::Mat nearest(left_bgr.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  cv::Mat seen(left_bgr.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < left_bgr.rows; ++y) {
    for (int x = 0; x < left_bgr.cols; ++x) {
      const float z = depth_m.at<float>(y, x);
      if (!(z > 0.0f)) continue;
      const int xr = x - static_cast<int>(std::lround(kFocalPx * kBaselineM / z));
      if (xr < 0 || z >= nearest.at<float>(y, xr)) continue;
      nearest.at<float>(y, xr) = z;
      right.at<cv::Vec3b>(y, xr) = left_bgr.at<cv::Vec3b>(y, x);
      seen.at<std::uint8_t>(y, xr) = 1;
    }
  }
  FillUnseen(seen, &right);
  return right;
}

core::Status WriteImage(const fs::path& path, const cv::Mat& image) {
  return cv::imwrite(path.string(), image)
             ? absl::OkStatus()
             : absl::FailedPreconditionError("cannot write " + path.string());
}

core::Status WriteTurn(const std::vector<target_id::TurnFrame>& turn, const fs::path& out) {
  PMF_RETURN_IF_ERROR(MakeFolder(out / "turn"));
  PMF_RETURN_IF_ERROR(MakeFolder(out / "stereo" / "left"));
  PMF_RETURN_IF_ERROR(MakeFolder(out / "stereo" / "right"));
  for (std::size_t i = 0; i < turn.size(); ++i) {
    const std::string stem = "frame" + std::to_string(100 + i);
    PMF_RETURN_IF_ERROR(WriteTurnFrame(out / "turn" / stem, turn[i].bgr, turn[i].depth_m));
    PMF_RETURN_IF_ERROR(WriteImage(out / "stereo" / "left" / (stem + ".png"), turn[i].bgr));
    PMF_RETURN_IF_ERROR(WriteImage(out / "stereo" / "right" / (stem + ".png"),
                                   RightView(turn[i].bgr, turn[i].depth_m)));
  }
  return IdealRig(turn.front().bgr.size()).Save(out / "stereo" / "calibration.yml");
}

// A real photo from the data dir with every pixel `depth_m` deep.
core::Status WriteScene(const fs::path& dir, const std::string& file, float depth_m) {
  const fs::path photo = core::DataDir() / "opencv" / file;
  const cv::Mat bgr = cv::imread(photo.string());
  if (bgr.empty())
    return absl::NotFoundError("cannot read " + photo.string() + ": run scripts/setup");
  const cv::Mat depth(bgr.size(), CV_32F, cv::Scalar(depth_m));
  return WriteTurnFrame(dir / fs::path(file).stem(), bgr, depth);
}

}  // namespace

core::StatusOr<DemoTurnSummary> WriteDemoTurn(const fs::path& out_dir) {
  PMF_ASSIGN_OR_RETURN(auto appearances,
                       synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir()));
  const synthetic::Appearance* floral = nullptr;
  for (const auto& appearance : appearances) {
    if (appearance.name == "hawaiian") floral = &appearance;
  }
  if (floral == nullptr) {
    return absl::NotFoundError(std::string("no \"hawaiian\" appearance in ") + PMF_IDENTIFY_LABELS);
  }
  PMF_ASSIGN_OR_RETURN(
      const cv::Mat wall,
      synthetic::LoadBackground(core::DataDir() / "face-api" / "sample2.jpg", {640, 480}));
  const auto turn = synthetic::MakeTurn(*floral, wall, kTurnFrames, kSeed);
  PMF_RETURN_IF_ERROR(WriteTurn(turn, out_dir));
  PMF_RETURN_IF_ERROR(MakeFolder(out_dir / "scene"));
  PMF_RETURN_IF_ERROR(WriteScene(out_dir / "scene", "basketball1.png", 2.0f));
  PMF_RETURN_IF_ERROR(WriteScene(out_dir / "scene", "messi5.jpg", 3.0f));
  return DemoTurnSummary{static_cast<int>(turn.size()), 2};
}

}  // namespace pmf::tools
