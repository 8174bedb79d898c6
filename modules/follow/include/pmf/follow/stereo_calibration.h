// Calibration of the wheelchair's stereo rig (paper 000 section 2,
// reference.md 3.9): chessboard pairs -> StereoCalibration, kept in a YAML
// file, from which StereoDepth (stereo_depth.h) rectifies and measures depth.
//
// Units: images are pixels, origin top-left; the translation is metres.
// CalibrateStereo returns INVALID_ARGUMENT for empty, mis-sized or mis-typed
// images instead of letting OpenCV throw; cv::Exception never leaves here.
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::follow {

// A calibrated stereo rig: both cameras' pinhole + distortion models and the
// pose of the right camera relative to the left, as cv::stereoCalibrate
// gives them.
//
// File format (Save/Load): OpenCV FileStorage YAML ("%YAML:1.0"), keys
//   image_width, image_height  int     [px] size of the calibrated images
//   camera_matrix_left         3x3 f64 [px] [fx 0 cx; 0 fy cy; 0 0 1]
//   distortion_left            1xN f64 OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6
//                                      [s1 s2 s3 s4 [tx ty]]]], N = 4, 5, 8,
//                                      12 or 14; dimensionless (zeros for an
//                                      ideal lens)
//   camera_matrix_right        3x3 f64 [px]
//   distortion_right           1xN f64 as distortion_left
//   rotation                   3x3 f64 rotation matrix (not a Rodrigues vector)
//   translation                3x1 f64 [m]
//   rms_px                     real    [px] optional, the calibration's RMS
//                                      reprojection error (0 = unknown)
// rotation and translation map a point from left-camera to right-camera
// coordinates, X_right = rotation * X_left + translation (OpenCV's R, T).
// For a horizontal rig whose right camera sits B metres to the right of the
// left one, translation ~ (-B, 0, 0): translation is in METRES, so the
// chessboard square size given to calibration must be in metres. Matrices are
// written as `!!opencv-matrix` maps (rows, cols, dt: d, data); any numeric dt
// is accepted when loading.
struct StereoCalibration {
  cv::Size image_size;
  cv::Mat camera_matrix_left, distortion_left;
  cv::Mat camera_matrix_right, distortion_right;
  cv::Mat rotation;     // 3x3, left -> right camera coordinates
  cv::Mat translation;  // [m] 3x1, left -> right camera coordinates
  double rms_px = 0.0;  // [px] RMS reprojection error of the calibration; 0 = unknown

  // NOT_FOUND when `path` does not exist; INVALID_ARGUMENT naming the file and
  // the key when a key is missing or malformed, or the result fails Validate.
  static core::StatusOr<StereoCalibration> Load(const std::filesystem::path& path);
  // Validates first; FAILED_PRECONDITION when the file cannot be written.
  core::Status Save(const std::filesystem::path& path) const;
  // Positive image size and focal lengths, the sizes above, finite values, a
  // proper rotation (orthonormal, det +1) and a non-zero translation.
  core::Status Validate() const;
};

// Calibrates a stereo rig from chessboard pairs: findChessboardCorners +
// cornerSubPix in both images of each pair, calibrateCamera per camera, then
// stereoCalibrate refining both cameras and the pose together. Pairs where
// either image does not show the whole board are skipped; fewer than 3 usable
// pairs is INVALID_ARGUMENT. `board_inner_corners` counts inner corners
// (columns, rows), e.g. 9x6 for a board of 10x7 squares; `square_m` [m] is the
// side of one square and sets the unit of the translation. The result's
// rms_px is stereoCalibrate's RMS reprojection error over both cameras.
// Images: 8-bit grey or BGR, all the same size.
core::StatusOr<StereoCalibration> CalibrateStereo(const std::vector<cv::Mat>& left,
                                                  const std::vector<cv::Mat>& right,
                                                  cv::Size board_inner_corners, double square_m);

}  // namespace pmf::follow
