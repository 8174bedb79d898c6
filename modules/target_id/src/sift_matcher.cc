#include "pmf/target_id/sift_matcher.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "absl/strings/str_cat.h"

namespace pmf::target_id {
namespace {

// A homography is fixed by 4 point pairs (paper 3.1 step 1).
constexpr int kHomographySample = 4;
// Plausible model -> input maps (see Plausible): the person at 1 m in the
// model and between 0.25 m and 10 m in the input is a linear scale of 4 to
// 0.1; a body turned 80 degrees from a model image foreshortens 1 / cos 80
// = 5.8 times; perspective across a torso changes the scale by less than 2.
constexpr double kMinScale = 0.1;
constexpr double kMaxScale = 4.0;
constexpr double kMaxAnisotropy = 6.0;
constexpr double kMinPerspective = 0.5;

std::vector<cv::DMatch> RatioTestMatches(const Features& model, const Features& input,
                                         double ratio) {
  // Brute-force L2, not FLANN: with <= 150 descriptors a side the exhaustive
  // search is ~22k distances (well under 1 ms), exact, deterministic, and
  // needs no index built per model image.
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(input.descriptors, model.descriptors, knn, /*k=*/2);
  std::vector<cv::DMatch> good;
  for (const std::vector<cv::DMatch>& pair : knn) {
    // A single model descriptor has no second neighbour: nothing to compare
    // against, so no evidence the match is distinctive.
    if (pair.size() < 2) continue;
    if (pair[0].distance < ratio * pair[1].distance) good.push_back(pair[0]);
  }
  return good;
}

// Whether `h` (model -> input) could be clothing seen again: orientation
// kept (a mirror image is another pattern), linear scale within
// [kMinScale, kMaxScale], anisotropy (foreshortening) at most kMaxAnisotropy,
// and little perspective over the inliers. Homographies fitted to chance
// matches are rarely all of that.
bool Plausible(const cv::Mat& h, const std::vector<cv::Point2f>& from,
               const std::vector<unsigned char>& inliers) {
  const cv::Matx33d m = h;
  const cv::Matx22d a(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
  const double det = cv::determinant(a);
  if (!(det > 0.0)) return false;
  cv::Vec2d singular;
  cv::SVD::compute(a, singular, cv::SVD::NO_UV);
  if (!(singular[1] > 0.0) || singular[0] / singular[1] > kMaxAnisotropy) return false;
  const double scale = std::sqrt(det);
  if (scale < kMinScale || scale > kMaxScale) return false;
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (!inliers[i]) continue;
    const double w = m(2, 0) * from[i].x + m(2, 1) * from[i].y + m(2, 2);
    if (!(w > kMinPerspective * m(2, 2) && w < m(2, 2) / kMinPerspective)) return false;
  }
  return true;
}

// Fills count->inliers and count->model_inliers.
void HomographyInliers(const Features& model, const Features& input,
                       const std::vector<cv::DMatch>& matches, const MatchConfig& config,
                       MatchCount* count) {
  if (static_cast<int>(matches.size()) < kHomographySample) return;
  std::vector<cv::Point2f> from, to;
  from.reserve(matches.size());
  to.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    from.push_back(model.keypoints[m.trainIdx].pt);
    to.push_back(input.keypoints[m.queryIdx].pt);
  }
  std::vector<unsigned char> inlier_mask;
  const cv::Mat homography =
      cv::findHomography(from, to, cv::RANSAC, config.ransac_reprojection_px, inlier_mask,
                         config.ransac_iterations, config.ransac_confidence);
  if (homography.empty()) return;
  if (config.plausible_homographies_only && !Plausible(homography, from, inlier_mask)) return;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (inlier_mask[i]) count->model_inliers.push_back(matches[i].trainIdx);
  }
  count->inliers = static_cast<int>(count->model_inliers.size());
}

// The `count` keypoints with the highest detector response (ties: first found).
Features Strongest(const Features& all, int count) {
  if (all.size() <= count) return all;
  std::vector<int> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return all.keypoints[a].response > all.keypoints[b].response;
  });
  order.resize(count);
  return SelectFeatures(all, order);
}

}  // namespace

Features SelectFeatures(const Features& all, const std::vector<int>& indices) {
  Features kept;
  kept.keypoints.reserve(indices.size());
  kept.descriptors.create(static_cast<int>(indices.size()), all.descriptors.cols,
                          all.descriptors.type());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    kept.keypoints.push_back(all.keypoints[indices[i]]);
    all.descriptors.row(indices[i]).copyTo(kept.descriptors.row(static_cast<int>(i)));
  }
  return kept;
}

core::Status MatchConfig::Validate() const {
  if (max_features < kHomographySample || max_features > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("match max_features must be in [4, 100000], got ", max_features));
  }
  if (max_input_features < kHomographySample || max_input_features > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("match max_input_features must be in [4, 100000], got ", max_input_features));
  }
  if (!(ratio > 0.0 && ratio <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat("match ratio must be in (0, 1], got ", ratio));
  }
  if (!(ransac_reprojection_px > 0.0 && std::isfinite(ransac_reprojection_px))) {
    return absl::InvalidArgumentError(
        absl::StrCat("match ransac_reprojection_px must be > 0, got ", ransac_reprojection_px));
  }
  if (ransac_iterations < 1 || ransac_iterations > 1000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("match ransac_iterations must be in [1, 1000000], got ", ransac_iterations));
  }
  if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("match ransac_confidence must be in (0, 1), got ", ransac_confidence));
  }
  return absl::OkStatus();
}

core::StatusOr<Features> ExtractFeatures(const cv::Mat& gray, const cv::Mat& mask, int keep) {
  if (gray.empty() || gray.type() != CV_8UC1) {
    return absl::InvalidArgumentError("SIFT needs a non-empty 8-bit single-channel image");
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gray.size())) {
    return absl::InvalidArgumentError("SIFT mask must be 8-bit single-channel, image-sized");
  }
  try {
    // All keypoints, then the strongest: OpenCV applies its own nfeatures
    // limit before the mask, which would spend the budget on the background.
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
    Features all;
    sift->detectAndCompute(gray, mask, all.keypoints, all.descriptors);
    return Strongest(all, keep);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("SIFT failed: ", e.what()));
  }
}

core::StatusOr<Features> ExtractFeatures(const cv::Mat& gray, const cv::Mat& mask,
                                         const MatchConfig& config) {
  return ExtractFeatures(gray, mask, config.max_input_features);
}

core::StatusOr<MatchCount> CountMatches(const Features& model, const Features& input,
                                        const MatchConfig& config) {
  MatchCount count;
  if (model.size() == 0 || input.size() == 0) return count;
  if (model.descriptors.cols != input.descriptors.cols ||
      model.descriptors.type() != input.descriptors.type()) {
    return absl::InvalidArgumentError(absl::StrCat("descriptors differ: ", model.descriptors.cols,
                                                   " vs ", input.descriptors.cols, " columns"));
  }
  try {
    const std::vector<cv::DMatch> matches = RatioTestMatches(model, input, config.ratio);
    count.tentative = static_cast<int>(matches.size());
    HomographyInliers(model, input, matches, config, &count);
    return count;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("SIFT matching failed: ", e.what()));
  }
}

}  // namespace pmf::target_id
