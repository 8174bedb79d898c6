#include "server/people_service.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/status_mapping.h"
#include "server/stream_route.h"

namespace pmf::server {
namespace {

// What the area classes are given of an owned part that may have failed to
// load: the part, or FAILED_PRECONDITION saying why there is none.
core::StatusOr<face_gallery::Gallery*> GalleryOrWhyNot(
    const core::StatusOr<std::unique_ptr<face_gallery::Gallery>>& gallery) {
  if (!gallery.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the face gallery did not open: ", gallery.status().message()));
  }
  return gallery->get();
}

core::StatusOr<pipeline::Pipeline*> PipelineOrWhyNot(
    const core::StatusOr<std::unique_ptr<pipeline::Pipeline>>& pipeline) {
  if (!pipeline.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the pose pipeline did not load: ", pipeline.status().message()));
  }
  return pipeline->get();
}

}  // namespace

PeopleService::PeopleService(core::StatusOr<std::unique_ptr<face_gallery::Gallery>> gallery,
                             core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                             core::ImageLimits limits, AnalysisAdmission& admission,
                             stream::StreamsConfig tracking, TokenCheck access, WatchConfig watch)
    : gallery_(std::move(gallery)),
      pipeline_(std::move(pipeline)),
      admission_(admission),
      streams_(std::move(tracking)),
      watchers_(watch.max_watchers),
      access_(std::move(access)),
      analysis_(PipelineOrWhyNot(pipeline_), limits, admission_, streams_, watchers_),
      tracks_(streams_),
      faces_(GalleryOrWhyNot(gallery_), PipelineOrWhyNot(pipeline_), limits, admission_),
      watch_(std::move(watch), streams_, watchers_) {}

template <typename Body>
grpc::Status PeopleService::Serve(const grpc::ServerContext& context, std::string_view method,
                                  Body&& body) {
  const std::string rpc = std::string("pmf.v1.PeopleManagement/").append(method);
  return GuardRpc(context, access_, rpc, [&] { return ToGrpcStatus(body()); });
}

template <typename Body>
grpc::Status PeopleService::ServeOnStream(const grpc::ServerContext& context,
                                          std::string_view method, std::string_view stream_id,
                                          Body&& body) {
  return Serve(context, method, [&]() -> core::Status {
    PMF_RETURN_IF_ERROR(CheckStreamRoute(context, stream_id, streams_.config().fleet_routing));
    return body();
  });
}

grpc::Status PeopleService::Analyze(grpc::ServerContext* context,
                                    const pmf::v1::AnalyzeRequest* request,
                                    pmf::v1::AnalyzeResponse* response) {
  return Serve(*context, "Analyze",
               [&] { return analysis_.Analyze(*context, *request, response); });
}

grpc::Status PeopleService::StreamAnalyze(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>* stream) {
  return Serve(*context, "StreamAnalyze",
               [&] { return analysis_.StreamAnalyze(*context, stream); });
}

grpc::Status PeopleService::ListTrackedPeople(grpc::ServerContext* context,
                                              const pmf::v1::ListTrackedPeopleRequest* request,
                                              pmf::v1::ListTrackedPeopleResponse* response) {
  return ServeOnStream(*context, "ListTrackedPeople", request->stream_id(),
                       [&] { return tracks_.List(*request, response); });
}

grpc::Status PeopleService::GetTrackedPerson(grpc::ServerContext* context,
                                             const pmf::v1::GetTrackedPersonRequest* request,
                                             pmf::v1::TrackedPerson* response) {
  return ServeOnStream(*context, "GetTrackedPerson", request->stream_id(),
                       [&] { return tracks_.Get(*request, response); });
}

grpc::Status PeopleService::SetTrackRole(grpc::ServerContext* context,
                                         const pmf::v1::SetTrackRoleRequest* request,
                                         pmf::v1::TrackedPerson* response) {
  return ServeOnStream(*context, "SetTrackRole", request->stream_id(),
                       [&] { return tracks_.SetRole(*request, response); });
}

grpc::Status PeopleService::ResetTracker(grpc::ServerContext* context,
                                         const pmf::v1::ResetTrackerRequest* request,
                                         pmf::v1::ResetTrackerResponse* response) {
  return ServeOnStream(*context, "ResetTracker", request->stream_id(),
                       [&] { return tracks_.Reset(*request, response); });
}

grpc::Status PeopleService::FindPeople(grpc::ServerContext* context,
                                       const pmf::v1::FindPeopleRequest* request,
                                       pmf::v1::FindPeopleResponse* response) {
  return ServeOnStream(*context, "FindPeople", request->stream_id(),
                       [&] { return tracks_.Find(*request, response); });
}

grpc::Status PeopleService::DescribePerson(grpc::ServerContext* context,
                                           const pmf::v1::DescribePersonRequest* request,
                                           pmf::v1::DescribePersonResponse* response) {
  return ServeOnStream(*context, "DescribePerson", request->stream_id(),
                       [&] { return tracks_.Describe(*request, response); });
}

grpc::Status PeopleService::LearnFace(grpc::ServerContext* context,
                                      const pmf::v1::LearnFaceRequest* request,
                                      pmf::v1::FaceIdentity* response) {
  return Serve(*context, "LearnFace", [&] { return faces_.Learn(*context, *request, response); });
}

grpc::Status PeopleService::ListFaces(grpc::ServerContext* context,
                                      const pmf::v1::ListFacesRequest*,
                                      pmf::v1::ListFacesResponse* response) {
  return Serve(*context, "ListFaces", [&] { return faces_.List(response); });
}

grpc::Status PeopleService::RenameFace(grpc::ServerContext* context,
                                       const pmf::v1::RenameFaceRequest* request,
                                       pmf::v1::FaceIdentity* response) {
  return Serve(*context, "RenameFace", [&] { return faces_.Rename(*request, response); });
}

grpc::Status PeopleService::ForgetFace(grpc::ServerContext* context,
                                       const pmf::v1::ForgetFaceRequest* request,
                                       pmf::v1::ForgetFaceResponse* response) {
  return Serve(*context, "ForgetFace", [&] { return faces_.Forget(*request, response); });
}

grpc::Status PeopleService::SetAutoLearn(grpc::ServerContext* context,
                                         const pmf::v1::SetAutoLearnRequest* request,
                                         pmf::v1::SetAutoLearnResponse* response) {
  return Serve(*context, "SetAutoLearn", [&] { return faces_.SetAutoLearn(*request, response); });
}

grpc::Status PeopleService::GetFaceThumbnail(grpc::ServerContext* context,
                                             const pmf::v1::GetFaceThumbnailRequest* request,
                                             pmf::v1::FaceThumbnail* response) {
  return Serve(*context, "GetFaceThumbnail", [&] { return faces_.Thumbnail(*request, response); });
}

grpc::Status PeopleService::ListStreams(grpc::ServerContext* context,
                                        const pmf::v1::ListStreamsRequest*,
                                        pmf::v1::ListStreamsResponse* response) {
  return Serve(*context, "ListStreams", [&] { return watch_.ListStreams(response); });
}

grpc::Status PeopleService::WatchStreams(grpc::ServerContext* context,
                                         const pmf::v1::WatchStreamsRequest* request,
                                         grpc::ServerWriter<pmf::v1::WatchedFrame>* writer) {
  return Serve(*context, "WatchStreams",
               [&] { return watch_.WatchStreams(*context, *request, writer); });
}

}  // namespace pmf::server
