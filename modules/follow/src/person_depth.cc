#include "pmf/follow/person_depth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace pmf::follow {
namespace {

bool Finite(double v) { return std::isfinite(v); }

core::Status CheckIntrinsics(const CameraIntrinsics& k) {
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || !Finite(k.fx) || !Finite(k.fy) || !Finite(k.cx) ||
      !Finite(k.cy)) {
    return absl::InvalidArgumentError("camera intrinsics need finite, positive fx and fy [px]");
  }
  return absl::OkStatus();
}

// The central part of the box, clipped to the image.
core::StatusOr<cv::Rect> CentralRegion(const core::Box& box, cv::Size image,
                                       const PersonDepthConfig& config) {
  if (!Finite(box.x) || !Finite(box.y) || !(box.width > 0.0f) || !(box.height > 0.0f) ||
      !Finite(box.width) || !Finite(box.height)) {
    return absl::InvalidArgumentError("person box must have a finite position and positive size");
  }
  const double w = box.width * config.central_width_fraction;
  const double h = box.height * config.central_height_fraction;
  const double left = box.x + (box.width - w) / 2.0;
  const double top = box.y + (box.height - h) / 2.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(left)));
  const int y0 = std::max(0, static_cast<int>(std::floor(top)));
  const int x1 = std::min(image.width, static_cast<int>(std::ceil(left + w)));
  const int y1 = std::min(image.height, static_cast<int>(std::ceil(top + h)));
  if (x1 <= x0 || y1 <= y0) {
    return absl::InvalidArgumentError("the centre of the person box lies outside the " +
                                      std::to_string(image.width) + "x" +
                                      std::to_string(image.height) + " depth image");
  }
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// Known depths (finite, > 0) in `region`, sorted.
std::vector<float> SortedDepths(const cv::Mat& depth_m, const cv::Rect& region) {
  std::vector<float> depths;
  depths.reserve(region.area());
  for (int y = region.y; y < region.y + region.height; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = region.x; x < region.x + region.width; ++x) {
      if (row[x] > 0.0f && std::isfinite(row[x])) depths.push_back(row[x]);
    }
  }
  std::sort(depths.begin(), depths.end());
  return depths;
}

// Index range [first, last) of the sorted depths in [low, high].
struct Window {
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last - first; }
};

Window DepthsWithin(const std::vector<float>& sorted, double low, double high) {
  const auto first = std::lower_bound(sorted.begin(), sorted.end(), static_cast<float>(low));
  const auto last = std::upper_bound(first, sorted.end(), static_cast<float>(high));
  return {static_cast<std::size_t>(first - sorted.begin()),
          static_cast<std::size_t>(last - sorted.begin())};
}

double Median(const std::vector<float>& sorted, const Window& window) {
  const std::size_t n = window.size();
  const std::size_t mid = window.first + n / 2;
  return n % 2 == 1 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
}

// The nearest window [d_i, d_i + band] holding min_count depths: a sliding
// window over the sorted depths (two pointers), first hit wins. Empty when
// no window holds enough, e.g. depths spread over many metres.
Window NearestCluster(const std::vector<float>& sorted, double band_m, std::size_t min_count) {
  std::size_t last = 0;
  for (std::size_t first = 0; first < sorted.size(); ++first) {
    last = std::max(last, first);
    while (last < sorted.size() && sorted[last] <= sorted[first] + band_m) ++last;
    if (last - first >= min_count) return {first, last};
  }
  return {};
}

// The first window starts at the cluster's near edge; re-centring the band
// on its median twice settles on the cluster's middle (a mean-shift step
// with a flat kernel).
Window CentreCluster(const std::vector<float>& sorted, Window cluster, double band_m) {
  for (int i = 0; i < 2; ++i) {
    const double median = Median(sorted, cluster);
    const Window centred = DepthsWithin(sorted, median - band_m / 2.0, median + band_m / 2.0);
    if (centred.size() == 0) break;
    cluster = centred;
  }
  return cluster;
}

PersonLocation FromPinhole(double depth_m, const core::Box& box, const CameraIntrinsics& k,
                           int depth_pixels) {
  PersonLocation location;
  const double u = box.x + box.width / 2.0;  // [px] the box's centre column
  location.x_m = depth_m;
  // Image x grows to the right, robot y to the left.
  location.y_m = -(u - k.cx) / k.fx * depth_m;
  location.distance_m = std::hypot(location.x_m, location.y_m);
  location.bearing_rad = std::atan2(location.y_m, location.x_m);
  location.depth_pixels = depth_pixels;
  return location;
}

}  // namespace

CameraIntrinsics IntrinsicsFromMatrix(const cv::Matx33d& camera_matrix) {
  return {camera_matrix(0, 0), camera_matrix(1, 1), camera_matrix(0, 2), camera_matrix(1, 2)};
}

core::Status PersonDepthConfig::Validate() const {
  auto in_unit = [](double f) { return f > 0.0 && f <= 1.0; };
  if (!in_unit(central_width_fraction) || !in_unit(central_height_fraction)) {
    return absl::InvalidArgumentError("person depth config: central fractions must be in (0, 1]");
  }
  if (min_valid_pixels < 1) {
    return absl::InvalidArgumentError("person depth config: min_valid_pixels must be >= 1");
  }
  if (!(min_valid_fraction >= 0.0 && min_valid_fraction <= 1.0) || !in_unit(min_cluster_fraction)) {
    return absl::InvalidArgumentError(
        "person depth config: min_valid_fraction must be in [0, 1] and min_cluster_fraction in "
        "(0, 1]");
  }
  if (!(cluster_band_m > 0.0) || !Finite(cluster_band_m)) {
    return absl::InvalidArgumentError("person depth config: cluster_band_m must be positive [m]");
  }
  return absl::OkStatus();
}

core::StatusOr<PersonLocation> LocatePerson(const cv::Mat& depth_m, const core::Box& box,
                                            const CameraIntrinsics& intrinsics,
                                            const PersonDepthConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  PMF_RETURN_IF_ERROR(CheckIntrinsics(intrinsics));
  if (depth_m.empty() || depth_m.type() != CV_32FC1) {
    return absl::InvalidArgumentError("depth image must be a non-empty CV_32FC1 image [m]");
  }
  PMF_ASSIGN_OR_RETURN(const cv::Rect region, CentralRegion(box, depth_m.size(), config));
  const std::vector<float> depths = SortedDepths(depth_m, region);
  const auto needed = std::max<std::size_t>(
      config.min_valid_pixels,
      static_cast<std::size_t>(std::ceil(config.min_valid_fraction * region.area())));
  if (depths.size() < needed) {
    return absl::FailedPreconditionError(
        "too little depth on the person: " + std::to_string(depths.size()) + " of " +
        std::to_string(region.area()) + " central box pixels have depth, need " +
        std::to_string(needed) + " (person out of stereo range, or untextured)");
  }
  const auto min_count = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(config.min_cluster_fraction * depths.size())));
  const Window nearest = NearestCluster(depths, config.cluster_band_m, min_count);
  if (nearest.size() == 0) {
    return absl::FailedPreconditionError(
        "no depth cluster on the person: the depths in the box spread over more than " +
        std::to_string(config.cluster_band_m) + " m everywhere");
  }
  const Window cluster = CentreCluster(depths, nearest, config.cluster_band_m);
  return FromPinhole(Median(depths, cluster), box, intrinsics, static_cast<int>(cluster.size()));
}

cv::Mat ForegroundMask(const cv::Mat& depth_m, double centre_m, double tolerance_m) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1 || !(tolerance_m >= 0.0) || !Finite(centre_m)) {
    return cv::Mat();
  }
  // Unknown depth is 0 and must stay background even when the band reaches
  // down to 0: the lower bound is at least the smallest positive float.
  const double low = std::max<double>(centre_m - tolerance_m, std::numeric_limits<float>::min());
  const double high = centre_m + tolerance_m;
  cv::Mat mask;
  cv::inRange(depth_m, low, high, mask);  // NaN compares false: background
  return mask;
}

}  // namespace pmf::follow
