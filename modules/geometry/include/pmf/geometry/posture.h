// Posture (standing / sitting / lying) from one person's keypoints by scored
// rules (reference.md 3.3). Two rule sets:
// - ClassifyPosture: pmf's rules. Body-proportion cues normalised by the
//   person's own torso length, so they hold at any distance and for any camera
//   tilt, and an explicit "cannot tell" when the legs are out of view.
// - OriginalPostureScores: the original code's rules, kept as the measured
//   baseline (tests/pipeline reports both on labelled photos).
#pragma once

#include <string_view>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/limbs.h"

namespace pmf::geometry {

enum class Posture { kUndefined, kStanding, kSitting, kLying };

// "undefined", "standing", "sitting", "lying".
std::string_view PostureName(Posture posture);

// Rule points per class; unbounded, highest wins.
struct PostureScores {
  double standing = 0.0;
  double sitting = 0.0;
  double lying = 0.0;
};

struct PostureResult {
  Posture posture = Posture::kUndefined;
  PostureScores scores;
};

struct PostureConfig {
  float min_keypoint_score = kDefaultMinKeypointScore;
  // [points] the winner needs at least this many points (half of one full
  // leg cue: a thigh seen at a low score is not enough to call a class)...
  double min_score = 1.0;
  // [points] ...and must beat the runner-up by this much; else kUndefined.
  // Both set on tests/pipeline/labels/people.txt: walkers seen small score
  // 2.5 standing against 2.0 sitting.
  double min_margin = 0.5;
  // Out-of-frame body parts: MoveNet still places them, on the image border
  // with a low score (seen on every cropped group photo in tests/pipeline).
  // A keypoint within this share of the image height from the bottom edge
  // and scoring below `trusted_edge_score` is not used at all: its place says
  // where the frame ends, not where the body part is (a guessed knee on the
  // border reads as a short thigh, or as a long one when the hip is high).
  double edge_margin = 0.05;
  float trusted_edge_score = 0.3f;
  // A cue counts fully when its keypoints score at least this, in proportion
  // below: MoveNet scores guessed (hidden) legs 0.1-0.2 and seen ones mostly
  // above 0.3 on the labelled photos, with overlap.
  float full_evidence_score = 0.3f;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_keypoint_score", min_keypoint_score);
    f("min_score", min_score);
    f("min_margin", min_margin);
    f("edge_margin", edge_margin);
    f("trusted_edge_score", trusted_edge_score);
    f("full_evidence_score", full_evidence_score);
  }
  core::Status Validate() const;
};

// pmf's rules; see posture.cc for each cue and where its constants come from.
// `image_height` [px] of the image the keypoints are in.
PostureResult ClassifyPosture(const core::Person& person, int image_height,
                              const PostureConfig& config);

// The original code's rules, verbatim in meaning (reference.md 3.3), including
// its two image-position rules that assume Pepper's head camera parallel to
// the ground. Highest score wins, ties -> kUndefined. For measurement only.
PostureResult OriginalPosture(const core::Person& person, int image_height,
                              float min_keypoint_score);

}  // namespace pmf::geometry
