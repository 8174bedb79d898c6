// pmf.v1.PeopleManagement: checks the caller's token, guards each call and
// hands it to the class of its area (analysis_rpcs.h, track_rpcs.h,
// face_rpcs.h); their core::Status becomes the call's grpc::Status here,
// once. No algorithm lives here.
//
// Sync API rather than the callback API: every handler is CPU-bound and
// blocks for a forward pass (tens of ms), which the sync server's thread pool
// is built for, whereas callback reactions must not block gRPC's threads;
// StreamAnalyze is a plain read/write loop too.
#pragma once

#include <memory>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/stream/streams.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/access.h"
#include "server/analysis_admission.h"
#include "server/analysis_rpcs.h"
#include "server/face_rpcs.h"
#include "server/server_config.h"
#include "server/stream_watchers.h"
#include "server/track_rpcs.h"
#include "server/watch_config.h"
#include "server/watch_rpcs.h"

namespace pmf::server {

class PeopleService final : public pmf::v1::PeopleManagement::Service {
 public:
  // `pipeline` may hold the error that kept it from loading (e.g. a missing
  // model): the server still serves health and reflection, and Analyze
  // answers FAILED_PRECONDITION with that error. The image calls take
  // `admission`'s slots (shared with PersonFollowing, outliving the
  // service): at most max_concurrent_analyses run at once; more wait in its
  // bounded queue or are refused (inflight_limit.h). Every call must pass
  // `access` (access.h).
  // `gallery` is the face gallery the pipeline's face stage uses (it must
  // outlive the pipeline, so the service owns both); when it did not open,
  // the face RPCs answer FAILED_PRECONDITION with its error. `watch`: the
  // operators' RPCs (watch_config.h).
  PeopleService(core::StatusOr<std::unique_ptr<face_gallery::Gallery>> gallery,
                core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                core::ImageLimits limits, AnalysisAdmission& admission,
                stream::StreamsConfig tracking = {}, TokenCheck access = {},
                WatchConfig watch = {});

  // Ends every WatchStreams call at once and refuses new ones; before the
  // gRPC server's shutdown, which would otherwise wait out its grace for them.
  void StopWatchers() { watchers_.Close(); }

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
  grpc::Status GetFaceThumbnail(grpc::ServerContext* context,
                                const pmf::v1::GetFaceThumbnailRequest* request,
                                pmf::v1::FaceThumbnail* response) override;

  grpc::Status ListStreams(grpc::ServerContext* context, const pmf::v1::ListStreamsRequest* request,
                           pmf::v1::ListStreamsResponse* response) override;
  grpc::Status WatchStreams(grpc::ServerContext* context,
                            const pmf::v1::WatchStreamsRequest* request,
                            grpc::ServerWriter<pmf::v1::WatchedFrame>* writer) override;

 private:
  // Runs `body` (returning core::Status) after the token check, inside the
  // exception guard, as pmf.v1.PeopleManagement/`method`.
  template <typename Body>
  grpc::Status Serve(const grpc::ServerContext& context, std::string_view method, Body&& body);
  // Serve for a tracker RPC on `stream_id`: in a fleet the call must carry
  // it as its pmf-stream-id metadata first (stream_route.h).
  template <typename Body>
  grpc::Status ServeOnStream(const grpc::ServerContext& context, std::string_view method,
                             std::string_view stream_id, Body&& body);

  // Declared before pipeline_: the pipeline's face stage points into it.
  core::StatusOr<std::unique_ptr<face_gallery::Gallery>> gallery_;
  core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline_;
  AnalysisAdmission& admission_;
  stream::Streams streams_;
  StreamWatchers watchers_;
  TokenCheck access_;
  // Point into the members above, hence declared after them.
  AnalysisRpcs analysis_;
  TrackRpcs tracks_;
  FaceRpcs faces_;
  WatchRpcs watch_;
};

}  // namespace pmf::server
