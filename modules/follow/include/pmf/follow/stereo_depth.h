// Depth from a stereo pair (paper 000 section 2, reference.md 3.9): the
// wheelchair's stereo camera gives the person's distance and the foreground
// the SIFT identifier learns from. Calibration (chessboard pairs ->
// StereoCalibration, a YAML file: stereo_calibration.h), rectification,
// semi-global block matching (OpenCV's StereoSGBM) and depth = f * B / d.
//
// Frames and units: images are pixels, origin top-left. Depth is metres along
// the rectified left camera's optical axis, in the rectified left image.
// Every function returns INVALID_ARGUMENT for empty, mis-sized or mis-typed
// images instead of letting OpenCV throw; cv::Exception never leaves here.
#pragma once

#include <array>
#include <memory>
#include <string_view>
#include <utility>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"
#include "pmf/follow/stereo_calibration.h"

namespace pmf::follow {

// How SGBM aggregates costs: OpenCV's StereoSGBM modes.
enum class SgbmMode {
  kFivePaths,   // MODE_SGBM
  kEightPaths,  // MODE_HH: full 8-direction DP
  kThreeWay,    // MODE_SGBM_3WAY
};
// As a config file spells them.
inline constexpr std::array<std::pair<SgbmMode, std::string_view>, 3> kSgbmModeNames{
    {{SgbmMode::kFivePaths, "sgbm"},
     {SgbmMode::kEightPaths, "hh"},
     {SgbmMode::kThreeWay, "sgbm_3way"}}};

// StereoSGBM parameters and the trusted depth range.
struct StereoDepthConfig {
  // [px] Smallest disparity searched. 0 for a parallel rig: a point at
  // infinity has disparity 0.
  int min_disparity = 0;
  // [px] Number of disparities searched, a multiple of 16 (SGBM's step).
  // Depths down to f * B / (min + num) are seen. 64: the paper's Bumblebee2
  // (f = 2.5 mm, B = 0.12 m, 512x384; assuming its 1024x768 sensor's 4.65 um
  // pixels binned to 9.3 um, f ~ 269 px) sees 269 * 0.12 / 64 = 0.50 m, the
  // near end of the paper's detection volume (0.5-5.5 m, section 2.1.1). The left-most min + num
  // columns get no disparity (the right image has no match range there).
  int num_disparities = 64;
  // [px] Odd side of the matched block. 5: within OpenCV's advised 3-11; keeps
  // a person 5 m away (~40 px wide at f = 400 px) many blocks wide while
  // averaging sensor noise.
  int block_size = 5;
  // Smoothness penalties P1 (disparity change of 1 px) and P2 (larger jumps)
  // per channel and block pixel: P = value * block_size^2, OpenCV's
  // stereo_match sample values 8 and 32 (SGBM needs P2 > P1).
  int p1_per_block_pixel = 8;
  int p2_per_block_pixel = 32;
  // [px] Largest allowed left-right consistency difference; rejects pixels
  // the right camera cannot see (beside a person's silhouette). -1 disables.
  int disp12_max_diff = 1;
  // Clip of SGBM's x-derivative prefilter: 63, OpenCV's sample value.
  int pre_filter_cap = 63;
  // [%] Margin by which the best match must beat the second best; 10 is in
  // OpenCV's advised 5-15 and drops ambiguous matches on untextured areas.
  int uniqueness_ratio = 10;
  // Speckle filter: connected regions up to speckle_window_size [px^2] whose
  // disparity varies by at most speckle_range [px] are removed as noise
  // (OpenCV advises 50-200 and 1-2).
  int speckle_window_size = 100;
  int speckle_range = 2;  // [px]
  // Measured on OpenCV's aloe pair at half size (block 5): 3-way 3.4% of
  // pixels off by > 2 px in 78 ms, 5 paths 3.7% in 86 ms, 8 paths 3.5% in
  // 680 ms.
  SgbmMode mode = SgbmMode::kThreeWay;
  // cv::stereoRectify's free scaling: 0 keeps only pixels valid in both
  // rectified images (no black borders, which SGBM cannot match); 1 keeps
  // every source pixel.
  double rectify_alpha = 0.0;
  // [m] Depths outside this range are returned as 0 (unknown): the paper's
  // detection volume (0.5-5.5 m, section 2.1.1). Far depths are also the
  // noisiest: the error grows as Z^2 / (f B) per pixel of disparity.
  double min_depth_m = 0.5;
  double max_depth_m = 5.5;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_disparity", min_disparity);
    f("num_disparities", num_disparities);
    f("block_size", block_size);
    f("p1_per_block_pixel", p1_per_block_pixel);
    f("p2_per_block_pixel", p2_per_block_pixel);
    f("disp12_max_diff", disp12_max_diff);
    f("pre_filter_cap", pre_filter_cap);
    f("uniqueness_ratio", uniqueness_ratio);
    f("speckle_window_size", speckle_window_size);
    f("speckle_range", speckle_range);
    f("mode", mode, kSgbmModeNames);
    f("rectify_alpha", rectify_alpha);
    f("min_depth_m", min_depth_m);
    f("max_depth_m", max_depth_m);
  }
  core::Status Validate() const;
};

// A rectified pair: row y of one image matches row y of the other.
struct RectifiedPair {
  cv::Mat left, right;  // 8-bit grey, the calibration's image size
};

// depth [m] = focal_px * baseline_m / disparity_px for disparity > 0; 0 where
// the disparity is <= 0 or not finite. CV_32FC1 in and out.
core::StatusOr<cv::Mat> DisparityToDepth(const cv::Mat& disparity_px, double focal_px,
                                         double baseline_m);

// Rectification maps of one calibrated rig plus the matcher's settings.
// Immutable after Create: the const methods may run concurrently (each call
// makes its own matcher).
class StereoDepth {
 public:
  // INVALID_ARGUMENT for an invalid calibration or config, and for rigs that
  // are not left/right (vertical, or left and right swapped: translation.x
  // must be negative).
  static core::StatusOr<std::unique_ptr<StereoDepth>> Create(const StereoCalibration& calibration,
                                                             const StereoDepthConfig& config);

  // Disparity [px] of an already rectified pair (e.g. OpenCV's aloe), no
  // calibration needed: CV_32FC1 at 1/16 px resolution, the left image's
  // size, 0 where unknown (no unique match, occluded, or in the left band of
  // min_disparity + num_disparities columns). Images: 8-bit grey or BGR,
  // same size and type, wider than that band.
  static core::StatusOr<cv::Mat> ComputeDisparity(const cv::Mat& left, const cv::Mat& right,
                                                  const StereoDepthConfig& config);

  // Undistorts and rectifies a raw pair (8-bit grey or BGR, the calibration's
  // image size) into the rectified left camera's frame.
  core::StatusOr<RectifiedPair> Rectify(const cv::Mat& left, const cv::Mat& right) const;
  // ComputeDisparity with this rig's config; the images must be rectified and
  // of the calibration's size.
  core::StatusOr<cv::Mat> Disparity(const cv::Mat& left_rectified,
                                    const cv::Mat& right_rectified) const;
  // Rectifies both, SGBM disparity, depth = f * B / d: CV_32FC1 [m] in the
  // rectified left image, 0 where unknown or outside [min_depth_m,
  // max_depth_m].
  core::StatusOr<cv::Mat> Depth(const cv::Mat& left_bgr_or_gray, const cv::Mat& right) const;

  // [px] Pinhole matrix of the rectified left image (no distortion): the
  // intrinsics for locating people in Depth's output.
  const cv::Matx33d& rectified_camera_matrix() const { return rectified_camera_matrix_; }
  double baseline_m() const { return baseline_m_; }  // [m]
  cv::Size image_size() const { return image_size_; }
  const StereoDepthConfig& config() const { return config_; }

 private:
  StereoDepth() = default;

  StereoDepthConfig config_;
  cv::Size image_size_;
  cv::Mat left_map1_, left_map2_, right_map1_, right_map2_;  // cv::remap maps, CV_16SC2 + CV_16UC1
  cv::Matx33d rectified_camera_matrix_;
  double baseline_m_ = 0.0;
};

}  // namespace pmf::follow
