#include "server/people_service.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

// Issue areas named in UNIMPLEMENTED messages, so a client knows what to wait for.
constexpr std::string_view kTrackingArea = "people tracker";
constexpr std::string_view kDescriptionArea = "people query and description";

std::string RpcName(std::string_view method) {
  return std::string("pmf.v1.PeopleManagement/").append(method);
}

core::Status ValidateFeatures(const google::protobuf::RepeatedField<int>& features) {
  for (int i = 0; i < features.size(); ++i) {
    const int value = features.Get(i);
    if (value == pmf::v1::FEATURE_UNSPECIFIED || !pmf::v1::Feature_IsValid(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("features[", i, "] = ", value,
                       " is not a known Feature; leave `features` empty to compute everything"));
    }
  }
  return absl::OkStatus();
}

core::Status ValidateCamera(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_camera()) return absl::OkStatus();
  const double fov = request.camera().horizontal_fov_deg();
  // 0 = server default; a pinhole camera sees strictly less than 180 degrees.
  if (!std::isfinite(fov) || fov < 0.0 || fov >= 180.0) {
    return absl::InvalidArgumentError(absl::StrCat("camera.horizontal_fov_deg = ", fov,
                                                   " must be in [0, 180) degrees (0 = default)"));
  }
  return absl::OkStatus();
}

core::Status ValidateTimestamp(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_timestamp()) return absl::OkStatus();
  const auto& t = request.timestamp();
  if (t.seconds() < TimeUtil::kTimestampMinSeconds ||
      t.seconds() > TimeUtil::kTimestampMaxSeconds || t.nanos() < 0 || t.nanos() > 999'999'999) {
    return absl::InvalidArgumentError(
        "timestamp is outside the range google.protobuf.Timestamp allows");
  }
  return absl::OkStatus();
}

core::Status ValidateRequest(const pmf::v1::AnalyzeRequest& request) {
  PMF_RETURN_IF_ERROR(ValidateFeatures(request.features()));
  PMF_RETURN_IF_ERROR(ValidateCamera(request));
  return ValidateTimestamp(request);
}

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

PeopleService::PeopleService(core::StatusOr<std::unique_ptr<identity::Gallery>> gallery,
                             core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                             core::ImageLimits limits, int max_concurrent_analyses)
    : gallery_(std::move(gallery)),
      pipeline_(std::move(pipeline)),
      limits_(limits),
      analyses_(max_concurrent_analyses) {}

core::StatusOr<identity::Gallery*> PeopleService::Gallery() const {
  if (!gallery_.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the face gallery did not open: ", gallery_.status().message()));
  }
  return gallery_->get();
}

grpc::Status PeopleService::Analyze(grpc::ServerContext* context,
                                    const pmf::v1::AnalyzeRequest* request,
                                    pmf::v1::AnalyzeResponse* response) {
  return GuardRpc(RpcName("Analyze"), [&] { return DoAnalyze(*context, *request, response); });
}

grpc::Status PeopleService::DoAnalyze(const grpc::ServerContext& context,
                                      const pmf::v1::AnalyzeRequest& request,
                                      pmf::v1::AnalyzeResponse* response) {
  // Features whose stages do not exist yet (face, tracking, social) are
  // accepted and validated; the response leaves those fields unset.
  if (const core::Status valid = ValidateRequest(request); !valid.ok()) {
    return ToGrpcStatus(valid);
  }

  const InflightLimit::Slot slot(analyses_);
  if (!slot.acquired()) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        absl::StrCat("server busy: ", analyses_.max_inflight(),
                                     " Analyze calls already in progress; retry shortly"));
  }
  const auto decode_start = std::chrono::steady_clock::now();
  auto image = ImageFromRequest(request, limits_);
  if (!image.ok()) return ToGrpcStatus(image.status());
  const double decode_ms = MillisecondsSince(decode_start);

  if (!pipeline_.ok()) {
    return grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        absl::StrCat("the pose pipeline did not load: ", pipeline_.status().message()));
  }
  // A client that gave up (deadline, cancel) while its image decoded or
  // waited for the network does not get the network.
  if (context.IsCancelled()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled the call");
  }
  auto options = OptionsFromRequest(request);
  if (!options.ok()) return ToGrpcStatus(options.status());
  options->now_ms =
      request.has_timestamp() ? TimeUtil::TimestampToMilliseconds(request.timestamp()) : NowMs();
  auto analysis = (*pipeline_)->Analyze(*image, *options);
  if (!analysis.ok()) return ToGrpcStatus(analysis.status());

  pmf::v1::StageTiming* decode_timing = response->add_timings();
  decode_timing->set_stage("decode");
  decode_timing->set_milliseconds(decode_ms);
  ToProto(*analysis, response);
  response->set_stream_id(request.stream_id());
  *response->mutable_timestamp() =
      request.has_timestamp() ? request.timestamp() : TimeUtil::GetCurrentTime();
  spdlog::debug("Analyze: {}x{} px, {} people", analysis->image_width, analysis->image_height,
                analysis->people.size());
  return grpc::Status::OK;
}

grpc::Status PeopleService::StreamAnalyze(
    grpc::ServerContext*,
    grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>*) {
  return NotImplementedYet(RpcName("StreamAnalyze"), kTrackingArea);
}

grpc::Status PeopleService::ListTrackedPeople(grpc::ServerContext*,
                                              const pmf::v1::ListTrackedPeopleRequest*,
                                              pmf::v1::ListTrackedPeopleResponse*) {
  return NotImplementedYet(RpcName("ListTrackedPeople"), kTrackingArea);
}

grpc::Status PeopleService::GetTrackedPerson(grpc::ServerContext*,
                                             const pmf::v1::GetTrackedPersonRequest*,
                                             pmf::v1::TrackedPerson*) {
  return NotImplementedYet(RpcName("GetTrackedPerson"), kTrackingArea);
}

grpc::Status PeopleService::SetTrackRole(grpc::ServerContext*, const pmf::v1::SetTrackRoleRequest*,
                                         pmf::v1::TrackedPerson*) {
  return NotImplementedYet(RpcName("SetTrackRole"), kTrackingArea);
}

grpc::Status PeopleService::ResetTracker(grpc::ServerContext*, const pmf::v1::ResetTrackerRequest*,
                                         pmf::v1::ResetTrackerResponse*) {
  return NotImplementedYet(RpcName("ResetTracker"), kTrackingArea);
}

grpc::Status PeopleService::FindPeople(grpc::ServerContext*, const pmf::v1::FindPeopleRequest*,
                                       pmf::v1::FindPeopleResponse*) {
  return NotImplementedYet(RpcName("FindPeople"), kDescriptionArea);
}

grpc::Status PeopleService::DescribePerson(grpc::ServerContext*,
                                           const pmf::v1::DescribePersonRequest*,
                                           pmf::v1::DescribePersonResponse*) {
  return NotImplementedYet(RpcName("DescribePerson"), kDescriptionArea);
}

grpc::Status PeopleService::LearnFace(grpc::ServerContext*,
                                      const pmf::v1::LearnFaceRequest* request,
                                      pmf::v1::FaceIdentity* response) {
  return GuardRpc(RpcName("LearnFace"), [&] { return DoLearnFace(*request, response); });
}

grpc::Status PeopleService::DoLearnFace(const pmf::v1::LearnFaceRequest& request,
                                        pmf::v1::FaceIdentity* response) {
  if (request.name().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "LearnFace needs a name");
  }
  if (const core::Status name = identity::ValidateName(request.name()); !name.ok()) {
    return ToGrpcStatus(name);
  }
  std::optional<core::Box> hint;
  if (request.has_face_bbox()) {
    const auto& b = request.face_bbox();
    if (!(b.width() > 0 && b.height() > 0) || !std::isfinite(b.x()) || !std::isfinite(b.y())) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "face_bbox needs a finite position and a positive width and height");
    }
    hint = core::Box{b.x(), b.y(), b.width(), b.height()};
  }
  const InflightLimit::Slot slot(analyses_);
  if (!slot.acquired()) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        absl::StrCat("server busy: ", analyses_.max_inflight(),
                                     " image calls already in progress; retry shortly"));
  }
  auto image = ImageFromImageData(request.image(), limits_);
  if (!image.ok()) return ToGrpcStatus(image.status());
  if (!pipeline_.ok()) {
    return grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        absl::StrCat("the pose pipeline did not load: ", pipeline_.status().message()));
  }
  auto learned = (*pipeline_)->LearnFace(*image, request.name(), hint, NowMs());
  if (!learned.ok()) return ToGrpcStatus(learned.status());
  ToProto(*learned, response);
  spdlog::info("LearnFace: {} is identity {}", learned->name, learned->id);
  return grpc::Status::OK;
}

grpc::Status PeopleService::ListFaces(grpc::ServerContext*, const pmf::v1::ListFacesRequest*,
                                      pmf::v1::ListFacesResponse* response) {
  return GuardRpc(RpcName("ListFaces"), [&]() -> grpc::Status {
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto identities = (*gallery)->List();
    if (!identities.ok()) return ToGrpcStatus(identities.status());
    for (const identity::Identity& identity : *identities) {
      ToProto(identity, response->add_faces());
    }
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::RenameFace(grpc::ServerContext*,
                                       const pmf::v1::RenameFaceRequest* request,
                                       pmf::v1::FaceIdentity* response) {
  return GuardRpc(RpcName("RenameFace"), [&]() -> grpc::Status {
    if (request->identity_id().empty() || request->name().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "RenameFace needs an identity_id and a name");
    }
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto renamed = (*gallery)->Rename(request->identity_id(), request->name());
    if (!renamed.ok()) return ToGrpcStatus(renamed.status());
    ToProto(*renamed, response);
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::ForgetFace(grpc::ServerContext*,
                                       const pmf::v1::ForgetFaceRequest* request,
                                       pmf::v1::ForgetFaceResponse* response) {
  return GuardRpc(RpcName("ForgetFace"), [&]() -> grpc::Status {
    if (request->identity_id().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "ForgetFace needs an identity_id");
    }
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto known = (*gallery)->Get(request->identity_id());
    if (!known.ok()) return ToGrpcStatus(known.status());
    if (const core::Status forgot = (*gallery)->Forget(request->identity_id()); !forgot.ok()) {
      return ToGrpcStatus(forgot);
    }
    // Every stored embedding carries its face crop (a thumbnail) in the same row.
    response->set_removed_embeddings(known->embeddings);
    response->set_removed_crops(known->embeddings);
    spdlog::info("ForgetFace: identity {} and its {} embeddings removed", known->id,
                 known->embeddings);
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::SetAutoLearn(grpc::ServerContext*,
                                         const pmf::v1::SetAutoLearnRequest* request,
                                         pmf::v1::SetAutoLearnResponse* response) {
  return GuardRpc(RpcName("SetAutoLearn"), [&]() -> grpc::Status {
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    (*gallery)->SetAutoLearn(request->enabled());
    response->set_enabled((*gallery)->auto_learn());
    return grpc::Status::OK;
  });
}

}  // namespace pmf::server
