#include "pmf/follow/stereo_depth.h"

#include <cmath>
#include <string>
#include <string_view>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo_images.h"

namespace pmf::follow {
namespace {

using internal::CheckCalibratedSize;
using internal::CheckImage;
using internal::CheckPair;
using internal::SizeText;
using internal::ToGray;

int ToOpenCvMode(SgbmMode mode) {
  switch (mode) {
    case SgbmMode::kFivePaths:
      return cv::StereoSGBM::MODE_SGBM;
    case SgbmMode::kEightPaths:
      return cv::StereoSGBM::MODE_HH;
    case SgbmMode::kThreeWay:
      return cv::StereoSGBM::MODE_SGBM_3WAY;
  }
  return cv::StereoSGBM::MODE_SGBM_3WAY;
}

// Grey images: one channel, so P = value * block_size^2.
cv::Ptr<cv::StereoSGBM> MakeMatcher(const StereoDepthConfig& config) {
  const int block_area = config.block_size * config.block_size;
  return cv::StereoSGBM::create(
      config.min_disparity, config.num_disparities, config.block_size,
      config.p1_per_block_pixel * block_area, config.p2_per_block_pixel * block_area,
      config.disp12_max_diff, config.pre_filter_cap, config.uniqueness_ratio,
      config.speckle_window_size, config.speckle_range, ToOpenCvMode(config.mode));
}

// SGBM's CV_16S output is disparity * 16 (StereoMatcher::DISP_SCALE), with
// (min_disparity - 1) * 16 where it found no match. Unknown and non-positive
// disparities both become 0: neither gives a finite depth.
cv::Mat FromFixedPoint(const cv::Mat& fixed, int min_disparity) {
  constexpr int kScale = cv::StereoMatcher::DISP_SCALE;
  cv::Mat disparity;
  fixed.convertTo(disparity, CV_32F, 1.0 / kScale);
  disparity.setTo(0.0f, fixed < min_disparity * kScale);
  disparity.setTo(0.0f, disparity <= 0.0f);
  return disparity;
}

void ZeroOutsideRange(double min_m, double max_m, cv::Mat* depth) {
  depth->setTo(0.0f, *depth < min_m);
  depth->setTo(0.0f, *depth > max_m);
}

}  // namespace

core::Status StereoDepthConfig::Validate() const {
  auto bad = [](const std::string& what) {
    return absl::InvalidArgumentError("stereo depth config: " + what);
  };
  if (min_disparity < 0) return bad("min_disparity must be >= 0 [px]");
  if (num_disparities <= 0 || num_disparities % 16 != 0) {
    return bad("num_disparities must be a positive multiple of 16 [px]");
  }
  if (block_size < 1 || block_size % 2 == 0 || block_size > 31) {
    return bad("block_size must be odd, 1-31 [px]");
  }
  if (p1_per_block_pixel <= 0 || p2_per_block_pixel <= p1_per_block_pixel) {
    return bad("needs 0 < p1_per_block_pixel < p2_per_block_pixel");
  }
  if (disp12_max_diff < -1) return bad("disp12_max_diff must be >= 0 or -1 (off) [px]");
  if (pre_filter_cap < 1 || pre_filter_cap > 63) return bad("pre_filter_cap must be 1-63");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100)
    return bad("uniqueness_ratio must be 0-100 [%]");
  if (speckle_window_size < 0 || speckle_range < 0) {
    return bad("speckle_window_size and speckle_range must be >= 0");
  }
  if (!(rectify_alpha == -1.0 || (rectify_alpha >= 0.0 && rectify_alpha <= 1.0))) {
    return bad("rectify_alpha must be in [0, 1], or -1 for OpenCV's default");
  }
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m)) {
    return bad("needs 0 < min_depth_m < max_depth_m [m]");
  }
  return absl::OkStatus();
}

core::StatusOr<cv::Mat> DisparityToDepth(const cv::Mat& disparity_px, double focal_px,
                                         double baseline_m) {
  if (disparity_px.empty()) return absl::InvalidArgumentError("disparity image is empty");
  if (disparity_px.type() != CV_32FC1) {
    return absl::InvalidArgumentError("disparity must be CV_32FC1 [px], got " +
                                      cv::typeToString(disparity_px.type()));
  }
  if (!(focal_px > 0.0) || !std::isfinite(focal_px) || !(baseline_m > 0.0) ||
      !std::isfinite(baseline_m)) {
    return absl::InvalidArgumentError("focal length [px] and baseline [m] must be positive");
  }
  const float fb = static_cast<float>(focal_px * baseline_m);
  cv::Mat depth(disparity_px.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* d = disparity_px.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      z[x] = (d[x] > 0.0f && std::isfinite(d[x])) ? fb / d[x] : 0.0f;
    }
  }
  return depth;
}

core::StatusOr<std::unique_ptr<StereoDepth>> StereoDepth::Create(
    const StereoCalibration& calibration, const StereoDepthConfig& config) {
  PMF_RETURN_IF_ERROR(calibration.Validate());
  PMF_RETURN_IF_ERROR(config.Validate());
  const cv::Size size = calibration.image_size;
  std::unique_ptr<StereoDepth> stereo(new StereoDepth());
  stereo->config_ = config;
  stereo->image_size_ = size;
  try {
    cv::Mat r1, r2, p1, p2, q;
    // CALIB_ZERO_DISPARITY: both rectified images share the principal point,
    // so a point at infinity has disparity 0 and depth = f B / d holds.
    cv::stereoRectify(calibration.camera_matrix_left, calibration.distortion_left,
                      calibration.camera_matrix_right, calibration.distortion_right, size,
                      calibration.rotation, calibration.translation, r1, r2, p1, p2, q,
                      cv::CALIB_ZERO_DISPARITY, config.rectify_alpha, size);
    // A horizontal rig gets P2 = [f 0 cx -f B; 0 f cy 0; 0 0 1 0] (OpenCV
    // stereoRectify docs); a vertical one has the shift in row 1 instead.
    if (p2.at<double>(1, 3) != 0.0 || p2.at<double>(0, 3) == 0.0) {
      return absl::InvalidArgumentError(
          "stereo calibration is a vertical rig; depth needs a left/right pair");
    }
    stereo->baseline_m_ = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
    if (stereo->baseline_m_ <= 0.0) {
      return absl::InvalidArgumentError(
          "stereo calibration has the right camera on the left (translation.x > 0): are left and "
          "right swapped?");
    }
    stereo->rectified_camera_matrix_ = cv::Mat(p1(cv::Rect(0, 0, 3, 3)));
    cv::initUndistortRectifyMap(calibration.camera_matrix_left, calibration.distortion_left, r1, p1,
                                size, CV_16SC2, stereo->left_map1_, stereo->left_map2_);
    cv::initUndistortRectifyMap(calibration.camera_matrix_right, calibration.distortion_right, r2,
                                p2, size, CV_16SC2, stereo->right_map1_, stereo->right_map2_);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(std::string("stereo rectification failed: ") + e.what());
  }
  return stereo;
}

core::StatusOr<cv::Mat> StereoDepth::ComputeDisparity(const cv::Mat& left, const cv::Mat& right,
                                                      const StereoDepthConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  PMF_RETURN_IF_ERROR(CheckPair(left, right));
  if (left.type() != right.type()) {
    return absl::InvalidArgumentError(
        "left and right images differ in type: " + cv::typeToString(left.type()) + " and " +
        cv::typeToString(right.type()));
  }
  const int band = config.min_disparity + config.num_disparities;
  if (left.cols <= band + config.block_size) {
    return absl::InvalidArgumentError("images " + std::to_string(left.cols) +
                                      " px wide leave nothing to match with a disparity range up "
                                      "to " +
                                      std::to_string(band) + " px");
  }
  try {
    cv::Mat fixed;
    MakeMatcher(config)->compute(ToGray(left), ToGray(right), fixed);
    return FromFixedPoint(fixed, config.min_disparity);
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("stereo matching failed: ") + e.what());
  }
}

core::StatusOr<RectifiedPair> StereoDepth::Rectify(const cv::Mat& left,
                                                   const cv::Mat& right) const {
  PMF_RETURN_IF_ERROR(CheckPair(left, right));
  PMF_RETURN_IF_ERROR(CheckCalibratedSize(left, image_size_));
  try {
    RectifiedPair pair;
    cv::remap(ToGray(left), pair.left, left_map1_, left_map2_, cv::INTER_LINEAR);
    cv::remap(ToGray(right), pair.right, right_map1_, right_map2_, cv::INTER_LINEAR);
    return pair;
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("stereo rectification failed: ") + e.what());
  }
}

core::StatusOr<cv::Mat> StereoDepth::Disparity(const cv::Mat& left_rectified,
                                               const cv::Mat& right_rectified) const {
  PMF_RETURN_IF_ERROR(CheckPair(left_rectified, right_rectified));
  PMF_RETURN_IF_ERROR(CheckCalibratedSize(left_rectified, image_size_));
  return ComputeDisparity(left_rectified, right_rectified, config_);
}

core::StatusOr<cv::Mat> StereoDepth::Depth(const cv::Mat& left_bgr_or_gray,
                                           const cv::Mat& right) const {
  PMF_ASSIGN_OR_RETURN(RectifiedPair rectified, Rectify(left_bgr_or_gray, right));
  PMF_ASSIGN_OR_RETURN(cv::Mat disparity, Disparity(rectified.left, rectified.right));
  PMF_ASSIGN_OR_RETURN(cv::Mat depth,
                       DisparityToDepth(disparity, rectified_camera_matrix_(0, 0), baseline_m_));
  ZeroOutsideRange(config_.min_depth_m, config_.max_depth_m, &depth);
  return depth;
}

}  // namespace pmf::follow
