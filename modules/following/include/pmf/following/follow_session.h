// One Follow stream's state and its step per frame: the people in the left
// image (the pose stage's boxes), their distance and floor position from
// depth, which of them is the target (SIFT identifier with memory), and the
// controller's velocity command. Identify uses the same scoring without the
// memory and the controller.
//
// Frames: the camera is taken to sit on the robot's rotation axis looking
// forward, so the camera's (x forward, y left) is the robot frame.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/follow/follow_controller.h"
#include "pmf/follow/frame_depth.h"
#include "pmf/follow/person_depth.h"
#include "pmf/following/clothing.h"
#include "pmf/following/following_config.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/target_id/identifier.h"

namespace pmf::following {

// One candidate's score, with what the response reports about it.
struct ScoredCandidate {
  core::Box box;
  std::optional<follow::PersonLocation> location;  // none: too little depth on the person
  target_id::CandidateScore score;
  double threshold = 0;  // [matches] threshold(distance) of the model image scored against
};

struct Identification {
  std::vector<ScoredCandidate> candidates;
  int target = -1;  // index into candidates; -1 = not among them
};

// Scores `boxes` of one frame. Candidates without usable depth score 0.
// `clothing`: one signature per box (fused with SIFT, identifier.h), or empty.
// `should_stop` is asked before each candidate's SIFT (Identifier::Identify):
// true ends the call with DEADLINE_EXCEEDED.
core::StatusOr<Identification> IdentifyCandidates(
    target_id::Identifier& identifier, const target_id::AppearanceModel& model, const cv::Mat& bgr,
    const follow::FrameDepth& depth, std::span<const core::Box> boxes,
    std::span<const target_id::ClothingSignature> clothing, const follow::PersonDepthConfig& config,
    const std::function<bool()>& should_stop = {});

struct FollowStep {
  follow::FollowOutput output;
  std::optional<ScoredCandidate> target;  // the identified target of this frame
};

class FollowSession {
 public:
  // `pipeline` finds the people and their clothing colours (pose and the
  // clothing stage only) and outlives the session.
  static core::StatusOr<std::unique_ptr<FollowSession>> Create(
      std::shared_ptr<const target_id::AppearanceModel> model, pipeline::Pipeline* pipeline,
      const FollowingConfig& config);

  // time_s: the frame's capture time [s] (any epoch, increasing). Past
  // `deadline` the step ends with DEADLINE_EXCEEDED: checked after the pose
  // stage and before each candidate's identification; the controller is
  // then not updated (the frame did not happen for it).
  core::StatusOr<FollowStep> Step(
      double time_s, const cv::Mat& bgr, const follow::FrameDepth& depth,
      const follow::Odometry& odometry,
      std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt);

 private:
  FollowSession(std::shared_ptr<const target_id::AppearanceModel> model,
                pipeline::Pipeline* pipeline, const FollowingConfig& config,
                std::unique_ptr<follow::FollowController> controller);

  std::shared_ptr<const target_id::AppearanceModel> model_;
  pipeline::Pipeline* pipeline_;
  FollowingConfig config_;
  target_id::Identifier identifier_;
  std::unique_ptr<follow::FollowController> controller_;
};

}  // namespace pmf::following
