// The distance-dependent appearance model of one person (paper 000 sections
// 3.2-3.4.1, reference.md 3.8): SIFT features of the clothing seen from the
// directions of a recorded 360-degree turn, a match threshold per model
// image and distance, and the representative images that give a rough
// direction quickly.
//
// Build: the turn is recorded at model_distance_m (1 m). model_images frames
// are picked at regular intervals; each is cut to the person's box, its
// foreground taken from depth (1 +- 0.5 m), and SIFT run on the foreground;
// frames with fewer than min_features keypoints are dropped, the rest are
// the model images (in turn order, so neighbours in the list are neighbouring
// directions, circularly). The image shrunk by model_distance / d simulates
// the person at each threshold distance d; of the image's keypoints the
// match.max_features still matched at the farthest d are kept (ties by
// response: src/model_building.cc), and their matches against each shrunk
// image are the predicted count of its threshold curve, the threshold being
// threshold_fraction of that. The turn frames not picked as model images
// are the "second sequence" for the representatives (eq. 2).
//
// A built or loaded model is immutable: share it as
// std::shared_ptr<const AppearanceModel> between identifiers and threads.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/target_id/clothing_signature.h"
#include "pmf/target_id/sift_matcher.h"
#include "pmf/target_id/threshold_curve.h"

namespace pmf::target_id {

// One frame of the recorded turn.
struct TurnFrame {
  cv::Mat bgr;      // CV_8UC3 (CV_8UC1 grey is accepted too)
  cv::Mat depth_m;  // CV_32F [m], same size as bgr; empty = no depth: the whole box is foreground
  core::Box box;    // the person's box [px]; zero-size = the whole image
};

struct AppearanceModelConfig {
  int model_images = 30;                // frames picked at regular intervals (paper 3.2 step 2)
  double foreground_depth_m = 1.0;      // [m] foreground = depth_m within tolerance of this
  double foreground_tolerance_m = 0.5;  // [m] (paper 3.2 step 3: 1 +- 0.5 m)
  int min_features = 20;  // a frame with fewer SIFT keypoints is no model image (paper 3.2 step 4)
  // threshold = this fraction of the predicted matches. The paper's 0.3 was
  // fitted at 1-2.5 m on its own shirts; shrunk copies of the model image
  // predict far more matches than a real person gives at a distance (issue
  // 20's real photos: 25 / 13 / 14 inliers at 3 / 4 / 5 m where the uncapped
  // simulation predicts ~10 times that), so 0.3 refused the target past 2 m.
  // 0.1 was chosen on the tuning half of the vtest walkers
  // (pmf-eval-following): false accepts stayed 0.49 % there (0.12 % at 0.3)
  // while the floor below still keeps chance matches out.
  double threshold_fraction = 0.1;
  // Least threshold whatever the prediction [matches]. Not in the paper:
  // any 4 matches fit a homography exactly, so 4 "inliers" is no evidence.
  // On the synthetic turns of tests/target_id (4320 identifications of wrong
  // people, 1.0-2.5 m) chance reached 6 inliers (8 without
  // MatchConfig::plausible_homographies_only), hence 8. Where 30 % of the
  // prediction is less (beyond ~3 m for fine prints) the floor decides.
  double min_threshold = 8.0;
  int representatives = 6;  // paper 3.4.1: six, "with consideration of the processing speed"
  // [m] where the threshold curve is sampled (linear between, clamped
  // outside): every 0.25 m from the model distance to 4 m, past the paper's
  // 2.5-m tests (Table 1); a person farther away gets the 4-m threshold.
  std::vector<double> threshold_distances_m = {1.0,  1.25, 1.5,  1.75, 2.0,  2.25, 2.5,
                                               2.75, 3.0,  3.25, 3.5,  3.75, 4.0};
  double model_distance_m = 1.0;  // [m] the turn is recorded at 1 m (paper 3.2 step 1)
  MatchConfig match;              // SIFT and matching, the same for building and identifying
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("model_images", model_images);
    f("min_features", min_features);
    f("threshold_fraction", threshold_fraction);
    f("representatives", representatives);
    f("foreground_depth_m", foreground_depth_m);
    f("foreground_tolerance_m", foreground_tolerance_m);
    f("min_threshold", min_threshold);
    f("threshold_distances_m", threshold_distances_m);
    f("model_distance_m", model_distance_m);
    f.Section("sift", match);
  }
  core::Status Validate() const;
};

struct ModelImage {
  int turn_frame = 0;  // index of the turn frame it came from
  cv::Size size;       // [px] of the box it was cut from
  Features features;   // keypoints in box coordinates, descriptors CV_32F
  ThresholdCurve threshold;
};

class AppearanceModel {
 public:
  AppearanceModel() = default;  // empty: size() == 0; Build or Load make a usable one

  // INVALID_ARGUMENT for a bad config, an empty turn, a bad frame (see
  // TurnFrame) or a turn none of whose picked frames has min_features
  // foreground keypoints. The frames go through a TurnBuilder
  // (turn_builder.h), which keeps features, not frames: use it directly
  // when the turn arrives frame by frame.
  static core::StatusOr<AppearanceModel> Build(std::span<const TurnFrame> turn,
                                               const AppearanceModelConfig& config);

  int size() const { return static_cast<int>(images_.size()); }  // model images
  const ModelImage& image(int index) const { return images_.at(index); }
  const std::vector<ModelImage>& images() const { return images_; }
  // Indices of the representative model images, in the order eq. 2's greedy
  // maximisation chose them.
  const std::vector<int>& representatives() const { return representatives_; }
  // Threshold of model image `index` at `distance_m` [m] (0 for a bad index).
  double Threshold(int index, double distance_m) const;
  // The model image `step` places after `index` in turn order, circularly
  // (step -1 and +1 are its two neighbours).
  int Neighbour(int index, int step) const;
  const AppearanceModelConfig& config() const { return config_; }
  int turn_frames() const { return turn_frames_; }  // frames in the recorded turn

  // The target's shirt and trouser colours pooled over the turn (empty: not
  // known; the identifier then uses SIFT alone). Set by whoever ran the
  // clothing stage on the turn frames (modules/following).
  const ClothingSignature& clothing() const { return clothing_; }
  void set_clothing(ClothingSignature clothing) { clothing_ = std::move(clothing); }

  // A label for people and logs (the service stores its model id here).
  const std::string& name() const { return name_; }
  void set_name(std::string name) { name_ = std::move(name); }

  // Versioned binary file (magic, format version, payload size, FNV-1a 64
  // checksum; see src/model_file.cc), written to a temporary file in the
  // same directory, synced and renamed over `file`. Images are not stored.
  core::Status Save(const std::filesystem::path& file) const;
  // NOT_FOUND when `file` cannot be opened; FAILED_PRECONDITION for another
  // format version; INVALID_ARGUMENT for a file that is no model or is
  // damaged (truncated, checksum, inconsistent content). Messages name it.
  static core::StatusOr<AppearanceModel> Load(const std::filesystem::path& file);
  // The bytes Save writes, for a store that keeps models elsewhere than in
  // files (a fleet's database), and reading them back: errors as Load, the
  // messages naming `source`.
  std::string Encode() const;
  static core::StatusOr<AppearanceModel> Decode(std::string_view bytes, const std::string& source);

 private:
  friend struct ModelFileAccess;  // src/model_file.cc
  friend class TurnBuilder;       // fills a model frame by frame

  AppearanceModelConfig config_;
  std::vector<ModelImage> images_;
  std::vector<int> representatives_;
  int turn_frames_ = 0;
  std::string name_;
  ClothingSignature clothing_;
};

}  // namespace pmf::target_id
