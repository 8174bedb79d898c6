// One Follow stream's state and its step per frame: the people in the left
// image (the pose stage's boxes), their distance and floor position from
// depth, which of them is the target (SIFT identifier with memory), and the
// controller's velocity command. Identify uses the same scoring without the
// memory and the controller.
//
// Frames: the camera is taken to sit on the robot's rotation axis looking
// forward, so the camera's (x forward, y left) is the robot frame.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/follow/follow_controller.h"
#include "pmf/follow/person_depth.h"
#include "pmf/identify/identifier.h"
#include "pmf/pipeline/pipeline.h"
#include "server/depth_convert.h"

namespace pmf::server {

// What the following service needs besides the models.
struct FollowingConfig {
  identify::AppearanceModelConfig model;
  identify::IdentifierConfig identifier;
  follow::StereoDepthConfig stereo;
  follow::PersonDepthConfig person_depth;
  follow::FollowConfig follow;
  int max_turn_frames = 720;  // frames a CreateTargetModel stream may send (2 min at 6 fps)
  // Candidate boxes one Identify call may bring; more is RESOURCE_EXHAUSTED.
  // Each box is matched against the model's images, so this bounds a call's
  // work; 64 is limits.max_people_per_frame's default, as many people as a
  // frame may hold.
  int max_identify_candidates = 64;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    model.VisitFields(f);
    f("max_turn_frames", max_turn_frames);
    f("max_identify_candidates", max_identify_candidates);
    identifier.VisitFields(f);
    follow.VisitFields(f);
    f.Section("person_depth", person_depth);
    f.Section("stereo", stereo);
  }
  core::Status Validate() const;
};

// One candidate's score, with what the response reports about it.
struct ScoredCandidate {
  core::Box box;
  std::optional<follow::PersonLocation> location;  // none: too little depth on the person
  identify::CandidateScore score;
  double threshold = 0;  // [matches] threshold(distance) of the model image scored against
};

struct Identification {
  std::vector<ScoredCandidate> candidates;
  int target = -1;  // index into candidates; -1 = not among them
};

// Scores `boxes` of one frame. Candidates without usable depth score 0.
core::StatusOr<Identification> IdentifyCandidates(identify::Identifier& identifier,
                                                  const identify::AppearanceModel& model,
                                                  const cv::Mat& bgr, const FrameDepth& depth,
                                                  std::span<const core::Box> boxes,
                                                  const follow::PersonDepthConfig& config);

struct FollowStep {
  follow::FollowOutput output;
  std::optional<ScoredCandidate> target;  // the identified target of this frame
};

class FollowSession {
 public:
  // `pipeline` finds the people (pose only) and outlives the session.
  static core::StatusOr<std::unique_ptr<FollowSession>> Create(
      std::shared_ptr<const identify::AppearanceModel> model, pipeline::Pipeline* pipeline,
      const FollowingConfig& config);

  // time_s: the frame's capture time [s] (any epoch, increasing).
  core::StatusOr<FollowStep> Step(double time_s, const cv::Mat& bgr, const FrameDepth& depth,
                                  const follow::Odometry& odometry);

 private:
  FollowSession(std::shared_ptr<const identify::AppearanceModel> model,
                pipeline::Pipeline* pipeline, const FollowingConfig& config,
                std::unique_ptr<follow::FollowController> controller);

  std::shared_ptr<const identify::AppearanceModel> model_;
  pipeline::Pipeline* pipeline_;
  FollowingConfig config_;
  identify::Identifier identifier_;
  std::unique_ptr<follow::FollowController> controller_;
};

// The people the pose stage finds in `bgr`: their boxes.
core::StatusOr<std::vector<core::Box>> FindPeople(pipeline::Pipeline& pipeline, const cv::Mat& bgr);

}  // namespace pmf::server
