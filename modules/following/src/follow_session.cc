#include "pmf/following/follow_session.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::following {

core::StatusOr<Identification> IdentifyCandidates(
    target_id::Identifier& identifier, const target_id::AppearanceModel& model, const cv::Mat& bgr,
    const follow::FrameDepth& depth, std::span<const core::Box> boxes,
    std::span<const target_id::ClothingSignature> clothing, const follow::PersonDepthConfig& config,
    const std::function<bool()>& should_stop) {
  if (!clothing.empty() && clothing.size() != boxes.size()) {
    return absl::InternalError("IdentifyCandidates: one clothing signature per box, or none");
  }
  Identification result;
  std::vector<target_id::Candidate> located;  // the candidates with a distance
  std::vector<int> located_index;             // their index in `boxes`
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    ScoredCandidate candidate;
    candidate.box = boxes[i];
    auto location = follow::LocatePerson(depth.depth_m, boxes[i], depth.camera, config);
    if (location.ok()) {
      candidate.location = *location;
      // Depth along the axis: what SIFT scales with.
      located.push_back({boxes[i], location->x_m,
                         clothing.empty() ? target_id::ClothingSignature{} : clothing[i]});
      located_index.push_back(static_cast<int>(i));
    } else if (location.status().code() != absl::StatusCode::kFailedPrecondition) {
      return absl::InvalidArgumentError(
          absl::StrCat("candidate ", i, ": ", location.status().message()));
    }
    result.candidates.push_back(candidate);
  }
  if (located.empty()) return result;
  PMF_ASSIGN_OR_RETURN(const target_id::IdentifyResult scored,
                       identifier.Identify(bgr, depth.depth_m, located, should_stop));
  for (std::size_t k = 0; k < located.size(); ++k) {
    ScoredCandidate& candidate = result.candidates[located_index[k]];
    candidate.score = scored.scores[k];
    if (candidate.score.model_image >= 0) {
      candidate.threshold = model.Threshold(candidate.score.model_image, located[k].distance_m);
    }
  }
  if (scored.target >= 0) result.target = located_index[scored.target];
  return result;
}

core::StatusOr<std::unique_ptr<FollowSession>> FollowSession::Create(
    std::shared_ptr<const target_id::AppearanceModel> model, pipeline::Pipeline* pipeline,
    const FollowingConfig& config) {
  if (model == nullptr) return absl::FailedPreconditionError("Follow needs a target model");
  if (pipeline == nullptr) {
    return absl::FailedPreconditionError(
        "Follow needs the pose stage to find people, and it is not loaded; run scripts/setup");
  }
  PMF_ASSIGN_OR_RETURN(auto controller, follow::FollowController::Create(config.follow));
  return std::unique_ptr<FollowSession>(
      new FollowSession(std::move(model), pipeline, config, std::move(controller)));
}

FollowSession::FollowSession(std::shared_ptr<const target_id::AppearanceModel> model,
                             pipeline::Pipeline* pipeline, const FollowingConfig& config,
                             std::unique_ptr<follow::FollowController> controller)
    : model_(model),
      pipeline_(pipeline),
      config_(config),
      identifier_(std::move(model), config.identifier),
      controller_(std::move(controller)) {}

core::StatusOr<FollowStep> FollowSession::Step(
    double time_s, const cv::Mat& bgr, const follow::FrameDepth& depth,
    const follow::Odometry& odometry,
    std::optional<std::chrono::steady_clock::time_point> deadline) {
  PMF_ASSIGN_OR_RETURN(const std::vector<SeenPerson> people, FindPeople(*pipeline_, bgr, deadline));
  std::vector<core::Box> boxes;
  std::vector<target_id::ClothingSignature> clothing;
  for (const SeenPerson& person : people) {
    boxes.push_back(person.box);
    clothing.push_back(person.clothing);
  }
  const auto past_deadline = [&] {
    return deadline.has_value() && std::chrono::steady_clock::now() > *deadline;
  };
  PMF_ASSIGN_OR_RETURN(const Identification identification,
                       IdentifyCandidates(identifier_, *model_, bgr, depth, boxes, clothing,
                                          config_.person_depth, past_deadline));
  FollowStep step;
  std::optional<follow::TargetObservation> observation;
  if (identification.target >= 0) {
    const ScoredCandidate& target = identification.candidates[identification.target];
    step.target = target;
    observation =
        follow::TargetObservation{target.location->x_m, target.location->y_m, target.score.score};
  }
  step.output = controller_->Update(time_s, odometry, observation);
  return step;
}

}  // namespace pmf::following
