// SIFT features of one image region and the paper's match count (paper 000
// section 3.1, reference.md 3.8): nearest-neighbour matches that pass Lowe's
// ratio test, of which only the inliers of a RANSAC homography (4-point
// samples) count.
//
// Thread-safe: every call makes its own detector and matcher.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::target_id {

struct MatchConfig {
  // SIFT keypoints kept per model image. Not the strongest by response (the
  // fine print of a shirt at 1 m, gone at 3 m) but those that survive the
  // distance: AppearanceModel keeps the keypoints still matched in the
  // model image shrunk to the farthest threshold distance first (see
  // appearance_model.h). Paper 3.4.2 works with ~80 per input image; 150
  // keeps brute-force matching well under 1 ms a model image here.
  int max_features = 150;
  // Strongest keypoints kept on a candidate's crop (by response). Issue 20's
  // real 1-5 m photos: capping the input at 150 left 6 inliers at 3 m where
  // the uncapped crop had 25; 500 keeps all of a 3-5 m torso and bounds the
  // matching of a close one (500 x 150 distances a model image).
  int max_input_features = 500;
  // Lowe's ratio test (Lowe 2004, section 7.1): a match counts when the
  // nearest descriptor is closer than 0.8 x the second nearest; that
  // rejects ~90 % of false matches and loses < 5 % of the correct ones.
  double ratio = 0.8;
  // [px] in the input image: a match is a homography inlier when the model
  // point, mapped by the homography, lands within this of its input point
  // (OpenCV's default; ~1 % of a torso 240 px tall at 1 m).
  double ransac_reprojection_px = 3.0;
  int ransac_iterations = 2000;      // most RANSAC draws (OpenCV default); fewer at confidence
  double ransac_confidence = 0.995;  // probability of having drawn one all-inlier sample
  // Count no inliers when the homography could not map clothing onto
  // clothing (mirrored, scaled beyond 0.1-4x, foreshortened > 6x, strongly
  // projective). Not in the paper: 4 chance matches always fit some
  // homography, and this keeps chance "inliers" of other people near 0.
  bool plausible_homographies_only = true;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("max_features", max_features);
    f("max_input_features", max_input_features);
    f("ratio", ratio);
    f("ransac_reprojection_px", ransac_reprojection_px);
    f("ransac_iterations", ransac_iterations);
    f("ransac_confidence", ransac_confidence);
    f("plausible_homographies_only", plausible_homographies_only);
  }
  core::Status Validate() const;
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;  // [px] in the region the features came from
  cv::Mat descriptors;                  // CV_32F, one 128-float row per keypoint
  int size() const { return static_cast<int>(keypoints.size()); }
};

// SIFT descriptor length; a loaded model must have it.
inline constexpr int kSiftDescriptorSize = 128;

// SIFT keypoints + descriptors of `gray` (CV_8UC1) where `mask` (CV_8UC1,
// same size; empty = everywhere) is non-zero, the `keep` strongest kept (by
// detector response). INVALID_ARGUMENT for a wrong type or size.
core::StatusOr<Features> ExtractFeatures(const cv::Mat& gray, const cv::Mat& mask, int keep);
// A candidate's (input) features: the config.max_input_features strongest.
core::StatusOr<Features> ExtractFeatures(const cv::Mat& gray, const cv::Mat& mask,
                                         const MatchConfig& config);

// The features at `indices` (in that order).
Features SelectFeatures(const Features& all, const std::vector<int>& indices);

struct MatchCount {
  int tentative = 0;               // matches that passed the ratio test
  int inliers = 0;                 // of those, RANSAC homography inliers (0 if < 4 tentative)
  std::vector<int> model_inliers;  // indices into the model's features of the inliers
};

// Matches `input` against `model` (each input descriptor's two nearest model
// descriptors, brute-force L2) and counts the homography inliers.
core::StatusOr<MatchCount> CountMatches(const Features& model, const Features& input,
                                        const MatchConfig& config);

}  // namespace pmf::target_id
