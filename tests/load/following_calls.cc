#include "following_calls.h"

#include <chrono>
#include <cstdint>
#include <utility>

#include <google/protobuf/util/time_util.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "synthetic_turn.h"

namespace pmf::server::testing {
namespace {

namespace synthetic = target_id::synthetic;
using grpc::StatusCode;

// A 320x240 camera: a person 1 m away is 160 px tall (half the test
// default's 640x480 and 240 px of tests/target_id, same field of view).
synthetic::SceneConfig SmallScene() {
  synthetic::SceneConfig scene;
  scene.canvas = {320, 240};
  scene.height_at_1m_px = 160;
  return scene;
}

// 12 frames, 30 degrees apart: enough for a model (the paper keeps 30 of a
// turn; fewer make each CreateTargetModel of the mix cheaper).
constexpr int kTurnFrames = 12;
constexpr int kFollowFrames = 2;
// Over following.max_identify_candidates' default (64): refused before any work.
constexpr int kTooManyCandidates = 65;
// [ms] Less than one candidate's SIFT: the call ends either way, in time or not.
constexpr int kTinyDeadlineMs = 2;
constexpr std::chrono::seconds kDeadline(60);  // the other calls', as load_test.cc's

std::string Jpeg(const cv::Mat& bgr) {
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
  return {bytes.begin(), bytes.end()};
}

void SetDepth(const cv::Mat& depth_m, pmf::v1::DepthSource* out) {
  pmf::v1::DepthImage* depth = out->mutable_depth();
  depth->set_width(depth_m.cols);
  depth->set_height(depth_m.rows);
  depth->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  const cv::Mat packed = depth_m.clone();
  depth->set_data(reinterpret_cast<const char*>(packed.data), packed.total() * sizeof(float));
}

void AddBox(const core::Box& box, float dx, pmf::v1::IdentifyRequest* request) {
  pmf::v1::BoundingBox* out = request->add_candidates();
  out->set_x(box.x + dx);
  out->set_y(box.y);
  out->set_width(box.width);
  out->set_height(box.height);
}

void SetDeadline(grpc::ClientContext& context, std::chrono::milliseconds in) {
  context.set_deadline(std::chrono::system_clock::now() + in);
}

FollowingOutcome Identify(pmf::v1::PersonFollowing::Stub& stub, std::string kind,
                          const pmf::v1::IdentifyRequest& request, std::set<StatusCode> expected,
                          std::chrono::milliseconds deadline = kDeadline) {
  grpc::ClientContext context;
  SetDeadline(context, deadline);
  pmf::v1::IdentifyResponse response;
  grpc::Status status = stub.Identify(&context, request, &response);
  if (status.ok() && response.scores_size() != request.candidates_size()) {
    status = grpc::Status(StatusCode::INTERNAL, "Identify: one score per candidate expected");
  }
  return {std::move(kind), std::move(status), std::move(expected)};
}

pmf::v1::FollowFrame FollowFrameAt(const FollowingInputs& inputs, std::int64_t time_ms) {
  pmf::v1::FollowFrame frame = inputs.follow;
  *frame.mutable_timestamp() = google::protobuf::util::TimeUtil::MillisecondsToTimestamp(time_ms);
  return frame;
}

// `frames` frames, each answered; then WritesDone, or gone without it when
// `abandon` (a robot that lost its network).
FollowingOutcome Follow(pmf::v1::PersonFollowing::Stub& stub, const FollowingInputs& inputs,
                        const std::string& model_id, int frames, bool abandon, int sequence) {
  grpc::ClientContext context;
  SetDeadline(context, kDeadline);
  auto stream = stub.Follow(&context);
  const std::int64_t start_ms = 1'700'000'000'000 + 10'000LL * sequence;
  int answered = 0;
  for (int i = 0; i < frames; ++i) {
    pmf::v1::FollowFrame frame = FollowFrameAt(inputs, start_ms + 100 * i);  // 10 fps
    frame.set_model_id(model_id);
    pmf::v1::FollowCommand command;
    if (!stream->Write(frame) || !stream->Read(&command)) break;
    ++answered;
  }
  if (answered < frames) return {"Follow(ended early)", stream->Finish(), {StatusCode::OK}};
  if (abandon) {
    context.TryCancel();
    return {"Follow(abandoned after 1 frame)", stream->Finish(), {StatusCode::CANCELLED}};
  }
  stream->WritesDone();
  return {"Follow(" + std::to_string(frames) + " frames)", stream->Finish(), {StatusCode::OK}};
}

// The whole turn, or only a first frame whose depth is half the image's size.
grpc::Status CreateFromTurn(pmf::v1::PersonFollowing::Stub& stub, const FollowingInputs& inputs,
                            bool bad_depth, pmf::v1::TargetModel* model) {
  grpc::ClientContext context;
  SetDeadline(context, kDeadline);
  auto writer = stub.CreateTargetModel(&context, model);
  for (const pmf::v1::TargetFrame& frame : inputs.turn) {
    if (!bad_depth) {
      if (!writer->Write(frame)) break;
      continue;
    }
    pmf::v1::TargetFrame wrong = frame;
    SetDepth(cv::Mat(120, 160, CV_32F, cv::Scalar(1.0f)), wrong.mutable_depth());
    writer->Write(wrong);
    break;
  }
  writer->WritesDone();
  return writer->Finish();
}

// Half the turn, then gone without WritesDone.
FollowingOutcome CreateAbandoned(pmf::v1::PersonFollowing::Stub& stub,
                                 const FollowingInputs& inputs) {
  grpc::ClientContext context;
  SetDeadline(context, kDeadline);
  pmf::v1::TargetModel model;
  auto writer = stub.CreateTargetModel(&context, &model);
  for (std::size_t i = 0; i < inputs.turn.size() / 2; ++i) {
    if (!writer->Write(inputs.turn[i]))
      return {"CreateTargetModel(ended early)", writer->Finish(), {StatusCode::OK}};
  }
  context.TryCancel();
  return {"CreateTargetModel(abandoned mid-turn)", writer->Finish(), {StatusCode::CANCELLED}};
}

FollowingOutcome CreateAndDelete(pmf::v1::PersonFollowing::Stub& stub,
                                 const FollowingInputs& inputs) {
  const std::string kind = "CreateTargetModel+DeleteTargetModel";
  pmf::v1::TargetModel model;
  const grpc::Status created = CreateFromTurn(stub, inputs, /*bad_depth=*/false, &model);
  if (!created.ok()) return {kind + "(create)", created, {StatusCode::OK}};
  // Deleted again, so the store (and the server's memory) does not grow
  // round after round.
  grpc::ClientContext context;
  SetDeadline(context, kDeadline);
  pmf::v1::DeleteTargetModelRequest request;
  request.set_model_id(model.model_id());
  pmf::v1::DeleteTargetModelResponse response;
  return {kind, stub.DeleteTargetModel(&context, request, &response), {StatusCode::OK}};
}

}  // namespace

core::StatusOr<FollowingInputs> MakeFollowingInputs(const std::string& photo_jpeg) {
  PMF_ASSIGN_OR_RETURN(const std::vector<synthetic::Appearance> appearances,
                       synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir()));
  if (appearances.size() < 2) {
    return absl::NotFoundError(std::string("fewer than two appearances in ") + PMF_IDENTIFY_LABELS);
  }
  const synthetic::SceneConfig scene = SmallScene();
  PMF_ASSIGN_OR_RETURN(
      const cv::Mat wall,
      synthetic::LoadBackground(core::DataDir() / "face-api" / "sample2.jpg", scene.canvas));
  FollowingInputs inputs;
  const std::vector<target_id::TurnFrame> turn =
      synthetic::MakeTurn(appearances[0], wall, kTurnFrames, /*seed=*/7, scene);
  for (std::size_t i = 0; i < turn.size(); ++i) {
    pmf::v1::TargetFrame frame;
    if (i == 0) frame.set_model_name("load target");
    frame.mutable_image()->set_encoded(Jpeg(turn[i].bgr));
    SetDepth(turn[i].depth_m, frame.mutable_depth());
    inputs.turn.push_back(std::move(frame));
  }

  synthetic::View view;
  view.angle_deg = 20.0;
  view.distance_m = 1.5;
  const synthetic::SyntheticFrame target = synthetic::Render(appearances[0], wall, view, scene);
  const synthetic::SyntheticFrame stranger = synthetic::Render(appearances[1], wall, view, scene);
  cv::Mat bgr, depth;
  cv::hconcat(target.bgr, stranger.bgr, bgr);
  cv::hconcat(target.depth_m, stranger.depth_m, depth);
  inputs.identify.mutable_image()->set_encoded(Jpeg(bgr));
  SetDepth(depth, inputs.identify.mutable_depth());
  AddBox(target.box, 0.0f, &inputs.identify);
  AddBox(stranger.box, static_cast<float>(scene.canvas.width), &inputs.identify);

  // The three women of the test's photo, all 2 m away: the pose stage finds
  // them and each is a candidate (none is the target).
  const cv::Mat photo = cv::imdecode(cv::Mat(1, static_cast<int>(photo_jpeg.size()), CV_8UC1,
                                             const_cast<char*>(photo_jpeg.data())),
                                     cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  if (photo.empty()) return absl::InvalidArgumentError("the test's photo does not decode");
  inputs.follow.mutable_image()->set_encoded(photo_jpeg);
  SetDepth(cv::Mat(photo.size(), CV_32F, cv::Scalar(2.0f)), inputs.follow.mutable_depth());
  return inputs;
}

core::StatusOr<std::string> CreateModel(pmf::v1::PersonFollowing::Stub& stub,
                                        const FollowingInputs& inputs) {
  pmf::v1::TargetModel model;
  const grpc::Status status = CreateFromTurn(stub, inputs, /*bad_depth=*/false, &model);
  if (!status.ok()) {
    return absl::InternalError("CreateTargetModel of the load turn: " + status.error_message());
  }
  return model.model_id();
}

int CountModels(pmf::v1::PersonFollowing::Stub& stub) {
  grpc::ClientContext context;
  SetDeadline(context, kDeadline);
  pmf::v1::ListTargetModelsResponse response;
  if (!stub.ListTargetModels(&context, {}, &response).ok()) return -1;
  return response.models_size();
}

FollowingOutcome FollowingCall(pmf::v1::PersonFollowing::Stub& stub, const FollowingInputs& inputs,
                               FollowingKind kind, int sequence) {
  pmf::v1::IdentifyRequest request = inputs.identify;
  request.set_model_id(inputs.model_id);
  switch (kind) {
    case FollowingKind::kIdentify:
      return Identify(stub, "Identify", request, {StatusCode::OK});
    case FollowingKind::kIdentifyTinyDeadline:
      return Identify(stub, "Identify(2 ms deadline)", request,
                      {StatusCode::OK, StatusCode::DEADLINE_EXCEEDED},
                      std::chrono::milliseconds(kTinyDeadlineMs));
    case FollowingKind::kIdentifyTooManyCandidates:
      while (request.candidates_size() < kTooManyCandidates) {
        *request.add_candidates() = request.candidates(0);
      }
      return Identify(stub, "Identify(65 candidates)", request, {StatusCode::RESOURCE_EXHAUSTED});
    case FollowingKind::kIdentifyUnknownModel:
      request.set_model_id("no-such-model");
      return Identify(stub, "Identify(unknown model)", request, {StatusCode::NOT_FOUND});
    case FollowingKind::kIdentifyBadDepthSize:
      SetDepth(cv::Mat(120, 160, CV_32F, cv::Scalar(1.5f)), request.mutable_depth());
      return Identify(stub, "Identify(depth of another size)", request,
                      {StatusCode::INVALID_ARGUMENT});
    case FollowingKind::kFollow:
      return Follow(stub, inputs, inputs.model_id, kFollowFrames, /*abandon=*/false, sequence);
    case FollowingKind::kFollowAbandoned:
      return Follow(stub, inputs, inputs.model_id, 1, /*abandon=*/true, sequence);
    case FollowingKind::kFollowUnknownModel: {
      FollowingOutcome outcome = Follow(stub, inputs, "no-such-model", 1, false, sequence);
      outcome.kind = "Follow(unknown model)";
      outcome.expected = {StatusCode::NOT_FOUND};
      return outcome;
    }
    case FollowingKind::kCreateAndDelete:
      return CreateAndDelete(stub, inputs);
    case FollowingKind::kCreateBadDepthSize: {
      pmf::v1::TargetModel model;
      return {"CreateTargetModel(depth of another size)",
              CreateFromTurn(stub, inputs, /*bad_depth=*/true, &model),
              {StatusCode::INVALID_ARGUMENT}};
    }
    case FollowingKind::kCreateAbandoned:
      return CreateAbandoned(stub, inputs);
  }
  return {"unknown kind", grpc::Status(StatusCode::INTERNAL, "unknown kind"), {StatusCode::OK}};
}

}  // namespace pmf::server::testing
