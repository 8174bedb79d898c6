// A person's distance and floor position from a depth image and their box
// (paper 000 section 2, reference.md 3.9), and the depth foreground the SIFT
// identifier learns from (the paper's 1 +- 0.5 m, section 3.2).
//
// The box of a person holds background (between the arms, beside the torso)
// and holes (untextured clothing, occlusion shadows) as well as the person.
// The distance is the median depth of the nearest well-supported depth
// cluster in the box's central part: background and holes do not pull it.
//
// Frames: depth [m] along the camera's optical axis, pixels of the depth
// image (for stereo: the rectified left image). The robot frame is x forward,
// y left, with the camera at its origin looking along x, parallel to the
// floor; the camera's height is ignored.
#pragma once

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::follow {

// Pinhole intrinsics of the depth image, no distortion (for stereo:
// StereoDepth::rectified_camera_matrix()).
struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0;  // [px] focal lengths
  double cx = 0.0, cy = 0.0;  // [px] principal point
};

// fx, fy, cx, cy of a [fx 0 cx; 0 fy cy; 0 0 1] matrix.
CameraIntrinsics IntrinsicsFromMatrix(const cv::Matx33d& camera_matrix);

struct PersonDepthConfig {
  // Fractions of the box's width and height, centred on the box, whose depth
  // is used. 0.5 x 0.6: for a standing person's box (keypoints or detector)
  // the central half of the width is torso, not the gaps beside it, and the
  // central 60% of the height skips the head's background and the floor.
  double central_width_fraction = 0.5;
  double central_height_fraction = 0.6;
  // Fewest pixels with depth in the central part: 50 px is a 7x7 patch, a
  // few SGBM blocks, and a person 5 m away at f = 400 px still has ~1600
  // central pixels.
  int min_valid_pixels = 50;
  // Fewest pixels with depth, as a fraction of the central part: below 10%
  // the stereo matcher failed on the person (untextured, out of range).
  double min_valid_fraction = 0.1;
  // [m] Depth width of a cluster: 0.5 m holds a person's front-to-back extent
  // (~0.3 m) plus stereo noise at a few metres; the paper's foreground band
  // is +-0.5 m at 1 m (section 3.2).
  double cluster_band_m = 0.5;
  // The nearest depth window holding at least this fraction of the central
  // part's valid pixels is the person: sparser nearer depths are mismatches
  // or small occluders (a hand, a chair back).
  double min_cluster_fraction = 0.25;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("central_width_fraction", central_width_fraction);
    f("central_height_fraction", central_height_fraction);
    f("min_valid_pixels", min_valid_pixels);
    f("min_valid_fraction", min_valid_fraction);
    f("cluster_band_m", cluster_band_m);
    f("min_cluster_fraction", min_cluster_fraction);
  }
  core::Status Validate() const;
};

struct PersonLocation {
  double distance_m = 0.0;  // [m] on the floor plane, sqrt(x^2 + y^2)
  // [m] robot frame: x forward (the person's depth), y left, from the
  // camera's optical axis through the box's centre column.
  double x_m = 0.0;
  double y_m = 0.0;
  // [rad] atan2(y, x): counter-clockwise, 0 = straight ahead, positive = to
  // the left.
  double bearing_rad = 0.0;
  int depth_pixels = 0;  // pixels of the cluster the distance came from
};

// depth_m: CV_32FC1 [m], 0 (or NaN) where unknown. INVALID_ARGUMENT for a
// bad image, box (empty, outside the image), intrinsics or config;
// FAILED_PRECONDITION when the box's central part has too little depth (the
// person is out of stereo range or untextured): the caller keeps its
// prediction.
core::StatusOr<PersonLocation> LocatePerson(const cv::Mat& depth_m, const core::Box& box,
                                            const CameraIntrinsics& intrinsics,
                                            const PersonDepthConfig& config);

// 255 where |depth - centre_m| <= tolerance_m and the depth is known (> 0),
// else 0; CV_8UC1 of depth_m's size. The paper's model foreground is
// ForegroundMask(depth, 1.0, 0.5). Returns an empty Mat when depth_m is not
// a non-empty CV_32FC1 image or tolerance_m < 0.
cv::Mat ForegroundMask(const cv::Mat& depth_m, double centre_m, double tolerance_m);

}  // namespace pmf::follow
