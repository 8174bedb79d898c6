#include "server/following_service.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"
#include "pmf/following/clothing.h"
#include "pmf/following/follow_session.h"
#include "pmf/target_id/turn_builder.h"
#include "server/depth_convert.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;
using Clock = std::chrono::steady_clock;

std::string RpcName(std::string_view method) {
  return std::string("pmf.v1.PersonFollowing/").append(method);
}

void ToProto(const following::TargetModelInfo& info, pmf::v1::TargetModel* out) {
  out->set_model_id(info.id);
  out->set_name(info.name);
  out->set_num_frames_received(info.frames_received);
  out->set_num_model_images(info.model_images);
  out->set_num_representatives(info.representatives);
  *out->mutable_created() = TimeUtil::MillisecondsToTimestamp(info.created_ms);
}

void ToProto(const following::ScoredCandidate& candidate, int index, pmf::v1::CandidateScore* out) {
  out->set_candidate_index(index);
  out->set_score(candidate.score.score);
  out->set_matches(candidate.score.inliers);
  out->set_threshold(candidate.threshold);
  out->set_distance(candidate.location ? candidate.location->distance_m : 0.0);
}

pmf::v1::TargetState ToProto(follow::FollowState state) {
  switch (state) {
    case follow::FollowState::kFollowing:
      return pmf::v1::TARGET_STATE_FOUND;
    case follow::FollowState::kPredicting:
      return pmf::v1::TARGET_STATE_PREDICTED;
    case follow::FollowState::kLost:
    case follow::FollowState::kStopped:
      return pmf::v1::TARGET_STATE_LOST;
  }
  return pmf::v1::TARGET_STATE_UNSPECIFIED;
}

// Each box is matched against the model's images: too many are refused
// before any work.
core::Status CheckCandidateCount(const pmf::v1::IdentifyRequest& request, int max_candidates) {
  if (request.candidates_size() <= max_candidates) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrCat("candidates has ", request.candidates_size(),
                   " boxes; following.max_identify_candidates allows ", max_candidates));
}

core::StatusOr<std::vector<core::Box>> BoxesFromRequest(const pmf::v1::IdentifyRequest& request) {
  if (request.candidates_size() == 0) {
    return absl::InvalidArgumentError("candidates is empty; give one box per person");
  }
  std::vector<core::Box> boxes;
  for (const auto& box : request.candidates()) {
    boxes.push_back({box.x(), box.y(), box.width(), box.height()});
  }
  return boxes;
}

// A turn frame: the whole image, foreground by depth.
core::StatusOr<target_id::TurnFrame> TurnFrameFromProto(const pmf::v1::TargetFrame& frame,
                                                        const following::FollowingConfig& config,
                                                        const core::ImageLimits& limits) {
  PMF_ASSIGN_OR_RETURN(cv::Mat bgr, ImageFromImageData(frame.image(), limits));
  PMF_ASSIGN_OR_RETURN(follow::FrameDepth depth,
                       DepthFromSource(frame.depth(), bgr, config.stereo, limits));
  return target_id::TurnFrame{std::move(bgr), std::move(depth.depth_m), core::Box{}};
}

// Turn frames' clothing kept per garment: 3 clusters of 32 frames spread
// over the turn (PoolSignature thins a longer turn evenly).
constexpr int kTurnClothingClusters = 96;

// The clothing of the largest person in a turn frame: the target, who
// stands 1 m from the camera. Nothing when the pose stage is not loaded or
// finds nobody (the model then identifies by SIFT alone).
core::Status PoolTurnClothing(pipeline::Pipeline* pipeline, const cv::Mat& bgr,
                              target_id::ClothingSignature* pooled) {
  if (pipeline == nullptr) return absl::OkStatus();
  PMF_ASSIGN_OR_RETURN(const std::vector<following::SeenPerson> people,
                       following::FindPeople(*pipeline, bgr));
  const following::SeenPerson* largest = nullptr;
  for (const following::SeenPerson& person : people) {
    if (largest == nullptr ||
        person.box.width * person.box.height > largest->box.width * largest->box.height) {
      largest = &person;
    }
  }
  if (largest != nullptr)
    target_id::PoolSignature(largest->clothing, kTurnClothingClusters, pooled);
  return absl::OkStatus();
}

// One signature per client box: the clothing of the person the pose stage
// finds there (empty where nobody is found, or without the pose stage).
// Nothing is computed for a model without clothing (format 1, or made
// without the pose stage): the identifier would not use it.
core::StatusOr<std::vector<target_id::ClothingSignature>> ClothingOfBoxes(
    pipeline::Pipeline* pipeline, const target_id::AppearanceModel& model, const cv::Mat& bgr,
    const std::vector<core::Box>& boxes, std::chrono::steady_clock::time_point deadline) {
  std::vector<target_id::ClothingSignature> clothing(boxes.size());
  if (pipeline == nullptr || model.clothing().empty()) return clothing;
  PMF_ASSIGN_OR_RETURN(const std::vector<following::SeenPerson> people,
                       following::FindPeople(*pipeline, bgr, deadline));
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    clothing[i] = following::ClothingInBox(people, boxes[i]);
  }
  return clothing;
}

// [px] the image will decode to, from its header or raw size, before any
// decoding; 0x0 when the header does not say (the decoder then refuses it).
cv::Size DecodedSize(const pmf::v1::ImageData& image) {
  if (image.has_raw()) return {std::max(0, image.raw().width()), std::max(0, image.raw().height())};
  const auto& encoded = image.encoded();
  auto header = core::ReadImageHeader(
      {reinterpret_cast<const std::uint8_t*>(encoded.data()), encoded.size()});
  if (!header.ok()) return {0, 0};
  return {header->width, header->height};
}

// [byte/px] of a decoded turn frame: BGR (3), depth in metres (4) and one
// more float image (4) for a conversion copy (UINT16_MM -> metres) or the
// stereo pair's right image.
constexpr std::int64_t kDecodedFrameBytesPerPixel = 11;

// What one turn frame's decode + TurnBuilder::Add allocates at once, and
// the parsed message itself, alive while it is worked on.
std::int64_t FrameWorkBytes(const pmf::v1::TargetFrame& frame,
                            const target_id::AppearanceModelConfig& config) {
  const cv::Size size = DecodedSize(frame.image());
  return static_cast<std::int64_t>(size.area()) * kDecodedFrameBytesPerPixel +
         target_id::TurnBuilder::AddWorkBytes(size, config) +
         static_cast<std::int64_t>(frame.ByteSizeLong());
}

// The call's deadline on the budget's clock (none: the clock's far future).
following::TurnMemoryBudget::Clock::time_point BudgetDeadline(const grpc::ServerContext& context) {
  using Clock = following::TurnMemoryBudget::Clock;
  const auto left = context.deadline() - std::chrono::system_clock::now();
  // A day stands for "no deadline" without overflowing the steady clock.
  constexpr auto kNoDeadline = std::chrono::hours(24);
  if (left > kNoDeadline) return Clock::now() + kNoDeadline;
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

// glibc keeps freed memory in its arenas for reuse, and frees mapped blocks
// only below its dynamic mmap threshold (raised up to 32 MB by every large
// block freed): after a turn's frames and SIFT scale spaces (hundreds of MB)
// the idle server stayed at 7.6 GB in issue 20. Each call's thread has its
// arena, so concurrent turns would each keep a frame's freed work (~300 MB
// at 1080p) resident beside the budget. malloc_trim hands the free pages of
// every arena back to the kernel: a few ms, next to ~1 s of SIFT per frame.
void ReturnFreedMemory() { malloc_trim(/*pad=*/0); }

// A step's work reservation that, when the step ends early, first hands the
// step's freed memory back to the kernel and only then its bytes to the
// budget, so the next step's memory never meets this one's freed pages.
struct WorkStep {
  following::TurnMemoryBudget::Reservation work;
  ~WorkStep() {
    if (work.bytes() > 0) ReturnFreedMemory();
  }  // then `work` is released
};

}  // namespace

FollowingService::FollowingService(core::StatusOr<std::unique_ptr<following::TargetStore>> store,
                                   pipeline::Pipeline* pipeline, following::FollowingConfig config,
                                   core::ImageLimits limits, AnalysisAdmission& admission,
                                   TokenCheck access)
    : store_(std::move(store)),
      pipeline_(pipeline),
      config_(std::move(config)),
      limits_(limits),
      admission_(admission),
      access_(std::move(access)),
      turn_budget_(static_cast<std::int64_t>(config_.max_turn_memory_mb) << 20) {}

core::StatusOr<following::TargetStore*> FollowingService::Store() {
  if (!store_.ok()) return store_.status();
  return store_->get();
}

grpc::Status FollowingService::CreateTargetModel(grpc::ServerContext* context,
                                                 grpc::ServerReader<pmf::v1::TargetFrame>* reader,
                                                 pmf::v1::TargetModel* response) {
  const grpc::Status status = BuildTargetModel(context, reader, response);
  return status.ok() ? ForgetIfUnclaimed(*context, response->model_id()) : status;
}

grpc::Status FollowingService::BuildTargetModel(grpc::ServerContext* context,
                                                grpc::ServerReader<pmf::v1::TargetFrame>* reader,
                                                pmf::v1::TargetModel* response) {
  return GuardRpc(*context, access_, RpcName("CreateTargetModel"), [&]() -> grpc::Status {
    // One slot for the whole call, not one per frame: the turn being built
    // (its features and a few crops, turn_builder.h) is held from the first
    // frame to the model, so the call counts against
    // max_concurrent_analyses all along, and that cap is what bounds how
    // many turns are in memory at once. The cost: a client that pauses
    // mid-turn holds its slot meanwhile (docs/api.md asks for a deadline).
    // The wait for it is bounded like Analyze's (max_queue_wait_ms, the
    // client's deadline). limits.max_request_ms is not applied: it is one
    // frame's analysis time, while an upload's length is set by the client's
    // network and frame count (bounded by following.max_turn_frames); the
    // client's own deadline ends the reads.
    const AnalysisAdmission::Deadline deadline = admission_.DeadlineFor(*context, Clock::now());
    const InflightLimit::Slot slot(admission_.slots(), deadline.at);
    if (!slot.acquired()) return ToGrpcStatus(admission_.Busy(slot, deadline));
    auto store = Store();
    if (!store.ok()) return ToGrpcStatus(store.status());
    auto info = BuildFromTurn(*context, reader, **store);
    ReturnFreedMemory();
    if (!info.ok()) return ToGrpcStatus(info.status());
    ToProto(*info, response);
    return grpc::Status::OK;
  });
}

// A cancelled stream (the client gone, its deadline passed) ends the reads as
// the end of the turn does: the model built from the frames so far never
// reaches the client, which cannot know its id, so it is not kept.
grpc::Status FollowingService::ForgetIfUnclaimed(const grpc::ServerContext& context,
                                                 const std::string& model_id) {
  if (!context.IsCancelled()) return grpc::Status::OK;
  if (auto store = Store(); store.ok()) (void)(*store)->Delete(model_id);
  return ToGrpcStatus(absl::CancelledError("the client cancelled the turn before its end"));
}

// Frame by frame: reserve the frame's work in the budget, decode, add to the
// builder, drop the frame; the builder keeps features (turn_builder.h).
core::StatusOr<following::TargetModelInfo> FollowingService::BuildFromTurn(
    grpc::ServerContext& context, grpc::ServerReader<pmf::v1::TargetFrame>* reader,
    following::TargetStore& store) {
  // Declared before the builder, so the builder's memory is freed before
  // its bytes return to the budget.
  following::TurnMemoryBudget::Reservation held = turn_budget_.Hold();
  PMF_ASSIGN_OR_RETURN(target_id::TurnBuilder builder,
                       target_id::TurnBuilder::Create(store.config()));
  const auto deadline = BudgetDeadline(context);
  const auto cancelled = [&context] { return context.IsCancelled(); };
  std::string name;
  target_id::ClothingSignature clothing;
  pmf::v1::TargetFrame frame;
  while (reader->Read(&frame)) {
    const int index = builder.frames();
    auto fail = [index](const absl::Status& status) {
      return absl::Status(status.code(), absl::StrCat("frame ", index, ": ", status.message()));
    };
    if (index == 0) {
      name = frame.model_name();
      PMF_RETURN_IF_ERROR(following::ValidateTargetName(name));  // before any frame's work
    }
    if (index >= config_.max_turn_frames) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "a turn may have at most ", config_.max_turn_frames, " frames (paper: 30 are kept)"));
    }
    auto work =
        turn_budget_.ReserveWork(FrameWorkBytes(frame, store.config()), deadline, cancelled);
    if (!work.ok()) return fail(work.status());
    WorkStep step{*std::move(work)};
    {
      auto turn_frame = TurnFrameFromProto(frame, config_, limits_);
      if (!turn_frame.ok()) return fail(turn_frame.status());
      PMF_RETURN_IF_ERROR(builder.Add(*turn_frame));  // names "turn frame <index>"
      const core::Status pooled = PoolTurnClothing(pipeline_, turn_frame->bgr, &clothing);
      if (!pooled.ok()) return fail(pooled);
    }                     // the decoded frame is freed here
    ReturnFreedMemory();  // the step's freed work leaves the resident set before its budget
    turn_budget_.Commit(step.work, held, builder.bytes());
  }
  if (builder.frames() == 0) return absl::InvalidArgumentError("the turn has no frames");
  // A cancelled stream ends the reads like the turn's end: the model would
  // be deleted unclaimed (ForgetIfUnclaimed), so it is not built at all.
  if (context.IsCancelled()) {
    return absl::CancelledError("the client cancelled the turn before its end");
  }
  auto work = turn_budget_.ReserveWork(builder.FinishWorkBytes(), deadline, cancelled);
  if (!work.ok()) return work.status();
  WorkStep step{*std::move(work)};
  PMF_ASSIGN_OR_RETURN(target_id::AppearanceModel model, std::move(builder).Finish());
  model.set_clothing(std::move(clothing));
  return store.Create(name, std::move(model), NowMs());
}

grpc::Status FollowingService::ListTargetModels(grpc::ServerContext* context,
                                                const pmf::v1::ListTargetModelsRequest*,
                                                pmf::v1::ListTargetModelsResponse* response) {
  return GuardRpc(*context, access_, RpcName("ListTargetModels"), [&]() -> grpc::Status {
    auto store = Store();
    if (!store.ok()) return ToGrpcStatus(store.status());
    auto infos = (*store)->List();
    if (!infos.ok()) return ToGrpcStatus(infos.status());
    for (const following::TargetModelInfo& info : *infos) ToProto(info, response->add_models());
    return grpc::Status::OK;
  });
}

grpc::Status FollowingService::DeleteTargetModel(grpc::ServerContext* context,
                                                 const pmf::v1::DeleteTargetModelRequest* request,
                                                 pmf::v1::DeleteTargetModelResponse*) {
  return GuardRpc(*context, access_, RpcName("DeleteTargetModel"), [&]() -> grpc::Status {
    auto store = Store();
    if (!store.ok()) return ToGrpcStatus(store.status());
    return ToGrpcStatus((*store)->Delete(request->model_id()));
  });
}

grpc::Status FollowingService::Identify(grpc::ServerContext* context,
                                        const pmf::v1::IdentifyRequest* request,
                                        pmf::v1::IdentifyResponse* response) {
  return GuardRpc(*context, access_, RpcName("Identify"), [&]() -> grpc::Status {
    const auto call_start = Clock::now();
    const core::Status count = CheckCandidateCount(*request, config_.max_identify_candidates);
    if (!count.ok()) return ToGrpcStatus(count);
    auto store = Store();
    if (!store.ok()) return ToGrpcStatus(store.status());
    auto model = (*store)->Get(request->model_id());
    if (!model.ok()) return ToGrpcStatus(model.status());
    auto boxes = BoxesFromRequest(*request);
    if (!boxes.ok()) return ToGrpcStatus(boxes.status());
    // The cheap checks above cost no slot; from the decode on, the call holds
    // an image and the cores as an Analyze does, under the same deadline.
    const AnalysisAdmission::Deadline deadline = admission_.DeadlineFor(*context, call_start);
    const InflightLimit::Slot slot(admission_.slots(), deadline.at);
    if (!slot.acquired()) return ToGrpcStatus(admission_.Busy(slot, deadline));
    auto bgr = ImageFromImageData(request->image(), limits_);
    if (!bgr.ok()) return ToGrpcStatus(bgr.status());
    auto depth = DepthFromSource(request->depth(), *bgr, config_.stereo, limits_);
    if (!depth.ok()) return ToGrpcStatus(depth.status());
    // One call, no previous frame: the representatives, then their neighbours.
    target_id::Identifier identifier(*model, config_.identifier);
    // Asked before each candidate's SIFT: a client that gave up (its deadline,
    // a cancel) or the server's limit stops the work there.
    const auto should_stop = [&] { return Clock::now() > deadline.at || context->IsCancelled(); };
    auto clothing = ClothingOfBoxes(pipeline_, **model, *bgr, *boxes, deadline.at);
    if (!clothing.ok()) return ToGrpcStatus(admission_.Overran(clothing.status(), deadline));
    auto result = following::IdentifyCandidates(identifier, **model, *bgr, *depth, *boxes,
                                                *clothing, config_.person_depth, should_stop);
    if (context->IsCancelled()) {
      return ToGrpcStatus(absl::CancelledError("the client cancelled the call"));
    }
    if (!result.ok()) return ToGrpcStatus(admission_.Overran(result.status(), deadline));
    for (std::size_t i = 0; i < result->candidates.size(); ++i) {
      ToProto(result->candidates[i], static_cast<int>(i), response->add_scores());
    }
    response->set_target_index(result->target);
    return grpc::Status::OK;
  });
}

grpc::Status FollowingService::Follow(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pmf::v1::FollowCommand, pmf::v1::FollowFrame>* stream) {
  return GuardRpc(*context, access_, RpcName("Follow"),
                  [&] { return FollowStream(context, stream); });
}

// A frame that cannot be used ends the stream with its status: the robot's
// client must notice (and stop) rather than drive on stale commands. So does
// a frame refused for want of a slot (RESOURCE_EXHAUSTED), as a StreamAnalyze
// frame does.
grpc::Status FollowingService::FollowStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pmf::v1::FollowCommand, pmf::v1::FollowFrame>* stream) {
  auto store = Store();
  if (!store.ok()) return ToGrpcStatus(store.status());
  std::unique_ptr<following::FollowSession> session;
  pmf::v1::FollowFrame frame;
  for (int index = 0; !context->IsCancelled() && stream->Read(&frame); ++index) {
    auto fail = [&](const absl::Status& status) {
      return ToGrpcStatus(
          absl::Status(status.code(), absl::StrCat("frame ", index, ": ", status.message())));
    };
    if (session == nullptr) {
      auto model = (*store)->Get(frame.model_id());
      if (!model.ok()) return fail(model.status());
      auto created = following::FollowSession::Create(*model, pipeline_, config_);
      if (!created.ok()) return fail(created.status());
      session = *std::move(created);
    }
    auto command = StepFrame(*context, *session, frame);
    if (!command.ok()) return fail(command.status());
    if (!stream->Write(*command)) break;
  }
  return grpc::Status::OK;
}

// Each frame is admitted on its own, as a StreamAnalyze frame is: a slot
// while its image is decoded and analysed, and a deadline from its arrival
// (limits.max_request_ms) or the stream's client deadline, whichever is nearer.
core::StatusOr<pmf::v1::FollowCommand> FollowingService::StepFrame(
    const grpc::ServerContext& context, following::FollowSession& session,
    const pmf::v1::FollowFrame& frame) {
  const auto frame_start = Clock::now();
  if (!frame.has_timestamp()) return absl::InvalidArgumentError("timestamp is required");
  const AnalysisAdmission::Deadline deadline = admission_.DeadlineFor(context, frame_start);
  const InflightLimit::Slot slot(admission_.slots(), deadline.at);
  if (!slot.acquired()) return admission_.Busy(slot, deadline);
  PMF_ASSIGN_OR_RETURN(const cv::Mat bgr, ImageFromImageData(frame.image(), limits_));
  PMF_ASSIGN_OR_RETURN(const follow::FrameDepth depth,
                       DepthFromSource(frame.depth(), bgr, config_.stereo, limits_));
  const follow::Odometry odometry{frame.odometry().x(), frame.odometry().y(),
                                  frame.odometry().theta()};
  const double time_s =
      static_cast<double>(TimeUtil::TimestampToMicroseconds(frame.timestamp())) * 1e-6;
  auto step = session.Step(time_s, bgr, depth, odometry, deadline.at);
  if (!step.ok()) return admission_.Overran(step.status(), deadline);
  pmf::v1::FollowCommand command;
  command.set_state(ToProto(step->output.state));
  if (step->output.target) {
    command.mutable_target_position()->set_x(step->output.target->x_m);
    command.mutable_target_position()->set_y(step->output.target->y_m);
  }
  if (step->target) {
    command.set_score(step->target->score.score);
    ToProto(step->target->box, command.mutable_target_bbox());
  }
  command.mutable_command()->set_linear(step->output.command.linear_mps);
  command.mutable_command()->set_angular(step->output.command.angular_radps);
  *command.mutable_timestamp() = frame.timestamp();
  return command;
}

}  // namespace pmf::server
