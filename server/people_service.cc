#include "server/people_service.h"

#include <chrono>
#include <cmath>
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
constexpr std::string_view kFacesArea = "face identification";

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

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

PeopleService::PeopleService(core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                             core::ImageLimits limits, int max_concurrent_analyses)
    : pipeline_(std::move(pipeline)), limits_(limits), analyses_(max_concurrent_analyses) {}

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

grpc::Status PeopleService::LearnFace(grpc::ServerContext*, const pmf::v1::LearnFaceRequest*,
                                      pmf::v1::FaceIdentity*) {
  return NotImplementedYet(RpcName("LearnFace"), kFacesArea);
}

grpc::Status PeopleService::ListFaces(grpc::ServerContext*, const pmf::v1::ListFacesRequest*,
                                      pmf::v1::ListFacesResponse*) {
  return NotImplementedYet(RpcName("ListFaces"), kFacesArea);
}

grpc::Status PeopleService::RenameFace(grpc::ServerContext*, const pmf::v1::RenameFaceRequest*,
                                       pmf::v1::FaceIdentity*) {
  return NotImplementedYet(RpcName("RenameFace"), kFacesArea);
}

grpc::Status PeopleService::ForgetFace(grpc::ServerContext*, const pmf::v1::ForgetFaceRequest*,
                                       pmf::v1::ForgetFaceResponse*) {
  return NotImplementedYet(RpcName("ForgetFace"), kFacesArea);
}

grpc::Status PeopleService::SetAutoLearn(grpc::ServerContext*, const pmf::v1::SetAutoLearnRequest*,
                                         pmf::v1::SetAutoLearnResponse*) {
  return NotImplementedYet(RpcName("SetAutoLearn"), kFacesArea);
}

}  // namespace pmf::server
