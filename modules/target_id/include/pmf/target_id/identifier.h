// Is one of these people the target? (paper 000 section 3.4.2, eq. 3;
// reference.md 3.8.) Each candidate's box is cut from the frame (foreground
// by depth around the candidate's distance), SIFT runs on that crop only,
// and its features are matched against a few model images:
//  1) if a model image matched the target in the previous frame, only it and
//     its two neighbours (circular over the turn);
//  2) otherwise the representative images, then the two neighbours of the
//     best of them.
// SIFT score = inliers / threshold(model image, distance); the best over the
// images tried. Fused with the clothing colours when both the model and the
// candidate have them (clothing_signature.h):
//   distance > colour_veto_de: score 0 (other clothes, whatever SIFT says);
//   else score = SIFT score + colour_weight x max(0, 1 - distance / colour_match_de).
// colour_weight < 1, so colour alone never makes a target. The target is the
// candidate with the highest score >= 1.
//
// As in the paper, step 1 has no fallback within the frame: when the three
// images miss, the frame has no target and the next frame starts from the
// representatives again.
//
// Not thread-safe (it remembers the previous frame): one Identifier per
// followed target and stream. The model is shared and never modified.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/clothing_signature.h"

namespace pmf::target_id {

struct Candidate {
  core::Box box;                    // [px] the person's box; zero-size = the whole image
  double distance_m = 0;            // [m] from depth; picks the threshold and the foreground
  ClothingSignature clothing = {};  // empty: colours not known (SIFT alone)
};

struct CandidateScore {
  double score = 0;       // SIFT fused with clothing (above); >= 1 can be the target
  double sift_score = 0;  // inliers / threshold(distance) of the best model image
  std::optional<double> clothing_distance;  // [dE*ab] unset: not compared
  int inliers = 0;                          // homography inliers against that image
  int model_image = -1;                     // index into the model of that image; -1 = none tried
  int model_images_tried = 0;               // model images this candidate was matched against
};

struct IdentifyResult {
  std::vector<CandidateScore> scores;  // one per candidate, in the given order
  int target = -1;                     // index of the highest score >= 1; -1 = none
  int model_images_tried = 0;          // sum over the candidates
};

struct IdentifierConfig {
  bool use_memory = true;  // step 1 above; false = always step 2
  // Neighbours tried on each side of the remembered or the best
  // representative image (paper 3.4.2: one each side, "three images").
  int neighbours = 1;
  // Clothing fusion, fitted on the tuning half of pmf-eval-following's
  // vtest walkers (docs/following.md): acceptance 9.3 % -> 14.6 % there with
  // no false accept, and 12.0 % -> 20.5 % on the held-out half.
  // [dE*ab] Clothing farther than this from the model's is someone else.
  // Lighting across that scene moves the same coat by up to ~25 dE, so the
  // veto sits above it.
  double colour_veto_de = 30.0;
  // [dE*ab] Clothing at distance 0 adds the full colour_weight, falling
  // linearly to nothing at this distance.
  double colour_match_de = 15.0;
  // Most a colour match adds to the SIFT score; < 1 so that colour alone (two
  // people dressed alike) never makes a target: SIFT must give at least
  // 1 - colour_weight of its threshold.
  double colour_weight = 0.7;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("use_memory", use_memory);
    f("neighbours", neighbours);
    f("colour_veto_de", colour_veto_de);
    f("colour_match_de", colour_match_de);
    f("colour_weight", colour_weight);
  }
  core::Status Validate() const;
};

class Identifier {
 public:
  // A null model makes every Identify fail with FAILED_PRECONDITION.
  explicit Identifier(std::shared_ptr<const AppearanceModel> model, IdentifierConfig config = {});

  // `bgr`: CV_8UC3 (or CV_8UC1); `depth_m`: CV_32F [m] of the same size, or
  // empty (then each box is all foreground). INVALID_ARGUMENT for an empty
  // or wrongly typed image or depth, a box that is not finite, negative or
  // entirely outside the image (partly outside: clipped), or a distance that
  // is not finite and > 0. On error the memory of the previous frame is kept.
  // `should_stop` (e.g. a deadline passed, the client gone) is asked before
  // each candidate: true ends the call with DEADLINE_EXCEEDED, so a caller
  // that gave up does not pay for the candidates after it (one candidate's
  // SIFT and matching is not interrupted).
  core::StatusOr<IdentifyResult> Identify(const cv::Mat& bgr, const cv::Mat& depth_m,
                                          std::span<const Candidate> candidates,
                                          const std::function<bool()>& should_stop = {});

  // Forgets the previous frame's match (a new stream, or the target was lost).
  void Reset() { previous_image_ = -1; }
  // Model image the target matched in the last frame; -1 = none.
  int previous_model_image() const { return previous_image_; }

 private:
  core::StatusOr<CandidateScore> ScoreCandidate(const Features& features, double distance_m) const;
  core::StatusOr<CandidateScore> MatchImages(const Features& features, double distance_m,
                                             const std::vector<int>& images,
                                             std::vector<bool>* tried) const;
  std::vector<int> AroundImage(int image) const;

  std::shared_ptr<const AppearanceModel> model_;
  IdentifierConfig config_;
  int previous_image_ = -1;
};

}  // namespace pmf::target_id
