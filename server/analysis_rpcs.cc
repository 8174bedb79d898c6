#include "server/analysis_rpcs.h"

#include <chrono>
#include <string>
#include <utility>

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include "pmf/core/clock.h"
#include "pmf/core/uuid.h"
#include "server/analyze_request.h"
#include "server/proto_convert.h"
#include "server/stream_route.h"
#include "server/track_convert.h"

namespace pmf::server {
namespace {

using core::MillisecondsSince;
using google::protobuf::util::TimeUtil;
using Clock = std::chrono::steady_clock;

void AddTiming(std::string stage, double milliseconds, pmf::v1::AnalyzeResponse* response) {
  pmf::v1::StageTiming* timing = response->add_timings();
  timing->set_stage(std::move(stage));
  timing->set_milliseconds(milliseconds);
}

}  // namespace

AnalysisRpcs::AnalysisRpcs(core::StatusOr<pipeline::Pipeline*> pipeline, core::ImageLimits limits,
                           AnalysisAdmission& admission, stream::Streams& streams,
                           StreamWatchers& watchers)
    : pipeline_(std::move(pipeline)),
      limits_(limits),
      admission_(admission),
      streams_(streams),
      watchers_(watchers) {}

core::Status AnalysisRpcs::Analyze(const grpc::ServerContext& context,
                                   const pmf::v1::AnalyzeRequest& request,
                                   pmf::v1::AnalyzeResponse* response) {
  PMF_RETURN_IF_ERROR(
      CheckStreamRoute(context, request.stream_id(), streams_.config().fleet_routing));
  return AnalyzeFrame(context, request, response);
}

core::Status AnalysisRpcs::AnalyzeFrame(const grpc::ServerContext& context,
                                        const pmf::v1::AnalyzeRequest& request,
                                        pmf::v1::AnalyzeResponse* response) {
  const auto call_start = Clock::now();
  PMF_RETURN_IF_ERROR(ValidateAnalyzeRequest(request));
  const AnalysisAdmission::Deadline deadline = admission_.DeadlineFor(context, call_start);
  const InflightLimit::Slot slot(admission_.slots(), deadline.at);
  if (!slot.acquired()) return admission_.Busy(slot, deadline);
  const auto decode_start = Clock::now();
  PMF_ASSIGN_OR_RETURN(const cv::Mat image, ImageFromRequest(request, limits_));
  const double decode_ms = MillisecondsSince(decode_start);
  PMF_ASSIGN_OR_RETURN(pipeline::Pipeline * pipeline, pipeline_);
  // A client that gave up (deadline, cancel) while its image decoded or
  // waited for the network does not get the network.
  if (context.IsCancelled()) return absl::CancelledError("the client cancelled the call");

  PMF_ASSIGN_OR_RETURN(pipeline::AnalyzeOptions options, OptionsFromRequest(request));
  options.now_ms = FrameTimeMs(request);
  options.gallery_now_ms = NowMs();
  PMF_ASSIGN_OR_RETURN(const std::shared_ptr<pipeline::StreamMemory> memory, MemoryOf(request));
  options.memory = memory.get();
  options.recompute_all = request.recompute_all();
  options.deadline = deadline.at;
  auto analysis = pipeline->Analyze(image, options);
  if (!analysis.ok()) return admission_.Overran(analysis.status(), deadline);

  if (slot.waited_ms() > 0) AddTiming("queue", slot.waited_ms(), response);
  AddTiming("decode", decode_ms, response);
  FrameInfoToProto(*analysis, response);
  const std::size_t people = analysis->people.size();
  PMF_RETURN_IF_ERROR(AddPeople(request, options, std::move(analysis->people), response));
  // The whole call on the server, queue included: a client's own latency
  // minus this is the network, (de)serialisation and its own work.
  AddTiming("server_total", MillisecondsSince(call_start), response);
  response->set_stream_id(request.stream_id());
  *response->mutable_timestamp() =
      request.has_timestamp() ? request.timestamp() : TimeUtil::GetCurrentTime();
  spdlog::debug("Analyze: {}x{} px, {} people", analysis->image_width, analysis->image_height,
                people);
  return CountAndPublish(request, image, *response);
}

core::Status AnalysisRpcs::CountAndPublish(const pmf::v1::AnalyzeRequest& request,
                                           const cv::Mat& image,
                                           const pmf::v1::AnalyzeResponse& response) {
  if (request.stream_id().empty()) return absl::OkStatus();
  std::int64_t frame_number = 0;
  const std::int64_t now_ms = NowMs();
  PMF_RETURN_IF_ERROR(streams_.With(request.stream_id(), /*create=*/true, now_ms,
                                    [&](stream::Stream& stream) -> core::Status {
                                      frame_number = stream.CountFrame(now_ms);
                                      return absl::OkStatus();
                                    }));
  watchers_.Publish(request.stream_id(), [&] {
    return std::make_shared<const WatchedStreamFrame>(request.stream_id(), frame_number, image,
                                                      response);
  });
  return absl::OkStatus();
}

core::StatusOr<std::shared_ptr<pipeline::StreamMemory>> AnalysisRpcs::MemoryOf(
    const pmf::v1::AnalyzeRequest& request) {
  std::shared_ptr<pipeline::StreamMemory> memory;
  if (request.stream_id().empty()) return memory;
  PMF_RETURN_IF_ERROR(streams_.With(request.stream_id(), /*create=*/true, NowMs(),
                                    [&](stream::Stream& stream) -> core::Status {
                                      memory = stream.memory();
                                      return absl::OkStatus();
                                    }));
  return memory;
}

core::Status AnalysisRpcs::AddPeople(const pmf::v1::AnalyzeRequest& request,
                                     const pipeline::AnalyzeOptions& options,
                                     std::vector<pipeline::PersonAnalysis> people,
                                     pmf::v1::AnalyzeResponse* response) {
  const bool social = options.features.social;
  if (request.stream_id().empty() || !WantsTracking(request)) {
    for (const stream::TrackedPerson& person :
         stream::UntrackedPeople(std::move(people), social, streams_.config().social.zones)) {
      ToProto(person, response->add_people());
    }
    return absl::OkStatus();
  }
  const auto track_start = Clock::now();
  stream::TrackedFrame tracked;
  PMF_RETURN_IF_ERROR(streams_.With(
      request.stream_id(), /*create=*/true, NowMs(), [&](stream::Stream& stream) -> core::Status {
        tracked = stream.Track(std::move(people), options.now_ms, social);
        return absl::OkStatus();
      }));
  ToProto(tracked, response);
  AddTiming("tracking", MillisecondsSince(track_start), response);
  return absl::OkStatus();
}

core::Status AnalysisRpcs::StreamAnalyze(
    const grpc::ServerContext& context,
    grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>* stream) {
  // Requests without a stream_id share one generated for this call, so a
  // stream is tracked without the client naming it.
  // It ends with the call: nobody can send it frames afterwards, and a
  // robot reconnecting again and again must not pile up streams until
  // tracking.max_streams refuses new ones.
  const std::string call_stream = "stream-" + core::NewUuidV4();
  struct DropAtEnd {
    stream::Streams& streams;
    const std::string& id;
    ~DropAtEnd() { streams.Drop(id); }
  } drop_at_end{streams_, call_stream};
  pmf::v1::AnalyzeRequest request;
  while (stream->Read(&request)) {
    // The call's own stream is on this server whatever the balancer did.
    if (request.stream_id().empty()) {
      request.set_stream_id(call_stream);
    } else {
      PMF_RETURN_IF_ERROR(
          CheckStreamRoute(context, request.stream_id(), streams_.config().fleet_routing));
    }
    pmf::v1::AnalyzeResponse response;
    // One bad frame ends the call with its status: the client learns which
    // frame failed, and frames after it are not silently dropped.
    PMF_RETURN_IF_ERROR(AnalyzeFrame(context, request, &response));
    if (!stream->Write(response)) return absl::CancelledError("the client stopped reading");
  }
  return absl::OkStatus();
}

}  // namespace pmf::server
