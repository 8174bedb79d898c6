// Analyze and StreamAnalyze: validate the request, take an analysis slot,
// decode the image, run the pipeline, track the people of a stream
// (modules/stream) and convert the result.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/stream/streams.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/analysis_admission.h"
#include "server/stream_watchers.h"

namespace pmf::server {

class AnalysisRpcs {
 public:
  // `pipeline` holds why there is none when it did not load (Analyze then
  // answers FAILED_PRECONDITION with that). The references must outlive
  // this. Each analysed frame of a stream is published to `watchers` once
  // its response is complete.
  AnalysisRpcs(core::StatusOr<pipeline::Pipeline*> pipeline, core::ImageLimits limits,
               AnalysisAdmission& admission, stream::Streams& streams, StreamWatchers& watchers);

  // In a fleet (tracking.fleet_routing) a request naming a stream_id must
  // carry it as the call's pmf-stream-id metadata (stream_route.h).
  core::Status Analyze(const grpc::ServerContext& context, const pmf::v1::AnalyzeRequest& request,
                       pmf::v1::AnalyzeResponse* response);
  // Analyze per frame until the client stops sending; the first failing
  // frame ends the call with its status. In a fleet, each frame naming a
  // stream_id is held to the call's pmf-stream-id as Analyze is.
  core::Status StreamAnalyze(
      const grpc::ServerContext& context,
      grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>* stream);

 private:
  // One frame, its route already checked.
  core::Status AnalyzeFrame(const grpc::ServerContext& context,
                            const pmf::v1::AnalyzeRequest& request,
                            pmf::v1::AnalyzeResponse* response);
  // The stream's memory of its previous frame; null without a stream_id.
  core::StatusOr<std::shared_ptr<pipeline::StreamMemory>> MemoryOf(
      const pmf::v1::AnalyzeRequest& request);
  // The people of the frame into `response`: tracked on the request's stream
  // when it asks for tracking (with the "tracking" timing), else as seen once.
  core::Status AddPeople(const pmf::v1::AnalyzeRequest& request,
                         const pipeline::AnalyzeOptions& options,
                         std::vector<pipeline::PersonAnalysis> people,
                         pmf::v1::AnalyzeResponse* response);

  // The frame counted on its stream and handed to the stream's watchers,
  // if any (a no-op without): `image` is shared with them, not copied.
  core::Status CountAndPublish(const pmf::v1::AnalyzeRequest& request, const cv::Mat& image,
                               const pmf::v1::AnalyzeResponse& response);

  core::StatusOr<pipeline::Pipeline*> pipeline_;
  core::ImageLimits limits_;
  AnalysisAdmission& admission_;
  stream::Streams& streams_;
  StreamWatchers& watchers_;
};

}  // namespace pmf::server
