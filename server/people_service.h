// pmf.v1.PeopleManagement: validates requests, converts them (proto_convert)
// and delegates to the pipeline. No algorithm lives here.
//
// Sync API rather than the callback API: every handler is CPU-bound and
// blocks for a forward pass (tens of ms), which the sync server's thread pool
// is built for, whereas callback reactions must not block gRPC's threads; the
// streaming RPCs to come (StreamAnalyze) are also plain read/write loops.
#pragma once

#include <memory>

#include <grpcpp/grpcpp.h>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/identity/gallery.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/access.h"
#include "server/inflight_limit.h"
#include "server/server_config.h"
#include "server/stream_trackers.h"

namespace pmf::server {

class PeopleService final : public pmf::v1::PeopleManagement::Service {
 public:
  // `pipeline` may hold the error that kept it from loading (e.g. a missing
  // model): the server still serves health and reflection, and Analyze
  // answers FAILED_PRECONDITION with that error. At most
  // `admission.max_inflight()` image calls run at once; more wait in its
  // bounded queue or are refused (inflight_limit.h). Every call must pass
  // `access` (access.h).
  // `gallery` is the face gallery the pipeline's face stage uses (it must
  // outlive the pipeline, so the service owns both); when it did not open,
  // the face RPCs answer FAILED_PRECONDITION with its error.
  PeopleService(core::StatusOr<std::unique_ptr<identity::Gallery>> gallery,
                core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                core::ImageLimits limits, const ServerConfig& admission,
                StreamTrackersConfig tracking = {}, TokenCheck access = {});

  grpc::Status Analyze(grpc::ServerContext* context, const pmf::v1::AnalyzeRequest* request,
                       pmf::v1::AnalyzeResponse* response) override;
  grpc::Status StreamAnalyze(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>* stream) override;

  grpc::Status ListTrackedPeople(grpc::ServerContext* context,
                                 const pmf::v1::ListTrackedPeopleRequest* request,
                                 pmf::v1::ListTrackedPeopleResponse* response) override;
  grpc::Status GetTrackedPerson(grpc::ServerContext* context,
                                const pmf::v1::GetTrackedPersonRequest* request,
                                pmf::v1::TrackedPerson* response) override;
  grpc::Status SetTrackRole(grpc::ServerContext* context,
                            const pmf::v1::SetTrackRoleRequest* request,
                            pmf::v1::TrackedPerson* response) override;
  grpc::Status ResetTracker(grpc::ServerContext* context,
                            const pmf::v1::ResetTrackerRequest* request,
                            pmf::v1::ResetTrackerResponse* response) override;
  grpc::Status FindPeople(grpc::ServerContext* context, const pmf::v1::FindPeopleRequest* request,
                          pmf::v1::FindPeopleResponse* response) override;
  grpc::Status DescribePerson(grpc::ServerContext* context,
                              const pmf::v1::DescribePersonRequest* request,
                              pmf::v1::DescribePersonResponse* response) override;

  grpc::Status LearnFace(grpc::ServerContext* context, const pmf::v1::LearnFaceRequest* request,
                         pmf::v1::FaceIdentity* response) override;
  grpc::Status ListFaces(grpc::ServerContext* context, const pmf::v1::ListFacesRequest* request,
                         pmf::v1::ListFacesResponse* response) override;
  grpc::Status RenameFace(grpc::ServerContext* context, const pmf::v1::RenameFaceRequest* request,
                          pmf::v1::FaceIdentity* response) override;
  grpc::Status ForgetFace(grpc::ServerContext* context, const pmf::v1::ForgetFaceRequest* request,
                          pmf::v1::ForgetFaceResponse* response) override;
  grpc::Status SetAutoLearn(grpc::ServerContext* context,
                            const pmf::v1::SetAutoLearnRequest* request,
                            pmf::v1::SetAutoLearnResponse* response) override;

 private:
  grpc::Status DoAnalyze(const grpc::ServerContext& context, const pmf::v1::AnalyzeRequest& request,
                         pmf::v1::AnalyzeResponse* response);
  // Tracks the analysed people of a stream and fills their track ids; with
  // `social`, their zones, waving and the events of their changes.
  core::Status TrackPeople(const pmf::v1::AnalyzeRequest& request, std::int64_t now_ms, bool social,
                           pmf::v1::AnalyzeResponse* response);
  // RESOURCE_EXHAUSTED saying whether the queue was full or the wait ran out.
  grpc::Status Busy(const InflightLimit::Slot& slot) const;
  grpc::Status DoLearnFace(const grpc::ServerContext& context,
                           const pmf::v1::LearnFaceRequest& request,
                           pmf::v1::FaceIdentity* response);
  // The gallery, or FAILED_PRECONDITION saying why there is none.
  core::StatusOr<identity::Gallery*> Gallery() const;

  // Declared before pipeline_: the pipeline's face stage points into it.
  core::StatusOr<std::unique_ptr<identity::Gallery>> gallery_;
  core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline_;
  core::ImageLimits limits_;
  InflightLimit analyses_;
  int max_request_ms_;  // [ms] ServerConfig::max_request_ms
  StreamTrackers trackers_;
  TokenCheck access_;
};

}  // namespace pmf::server
