#include "server/watch_rpcs.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"
#include "server/stream_route.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

// How long a watcher waits on the hub before looking whether its client
// cancelled: a closed console tab frees its slot within this.
constexpr std::chrono::milliseconds kCancelPoll{100};
// [frames/s] A slower request is held to this: one frame every 100 s still
// shows a stream is there, and the rate limit's period stays far inside the
// steady clock's range (1e-300 fps would overflow it).
constexpr double kMinWatchFps = 0.01;

// The calling thread runs under Linux's SCHED_IDLE while this lives, then
// under its old policy again (it is one of gRPC's server threads, reused for
// other calls). A watcher's work (downscale, JPEG, writes) then runs only on
// a core no other thread wants: the analysis threads never wait for it,
// their thread pool's joins are not held up behind it. A starved watcher
// only falls behind, which its newest-frame-only queue is made for.
class IdleSchedulingScope {
 public:
  IdleSchedulingScope() {
    changed_ = pthread_getschedparam(pthread_self(), &policy_, &param_) == 0;
    if (!changed_) return;
    const sched_param idle{};  // SCHED_IDLE takes priority 0
    changed_ = pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle) == 0;
  }
  ~IdleSchedulingScope() {
    if (changed_) pthread_setschedparam(pthread_self(), policy_, &param_);
  }
  IdleSchedulingScope(const IdleSchedulingScope&) = delete;
  IdleSchedulingScope& operator=(const IdleSchedulingScope&) = delete;

 private:
  bool changed_ = false;
  int policy_ = SCHED_OTHER;
  sched_param param_{};
};

}  // namespace

core::StatusOr<WatchRequest> ResolveWatchRequest(const pmf::v1::WatchStreamsRequest& request,
                                                 const WatchConfig& config, int* image_width) {
  if (!std::isfinite(request.max_fps()) || request.max_fps() < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("max_fps is ", request.max_fps(),
                                                   "; it must be >= 0 (0 = the server's ",
                                                   config.max_fps, ", watch.max_fps)"));
  }
  if (request.image_width() < 0) {
    return absl::InvalidArgumentError(absl::StrCat("image_width is ", request.image_width(),
                                                   "; it must be >= 0 (0 = the server's ",
                                                   config.image_width, " px, watch.image_width)"));
  }
  WatchRequest resolved;
  for (int i = 0; i < request.stream_ids_size(); ++i) {
    const std::string& id = request.stream_ids(i);
    if (id.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("stream_ids[", i, "] is empty"));
    }
    if (const core::Status length = stream::ValidateStreamIdLength(id); !length.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("stream_ids[", i, "]: ", length.message()));
    }
    resolved.stream_ids.insert(id);
  }
  resolved.max_fps = request.max_fps() == 0.0
                         ? config.max_fps
                         : std::clamp(request.max_fps(), kMinWatchFps, config.max_fps);
  *image_width = request.skip_images()        ? 0
                 : request.image_width() == 0 ? config.image_width
                                              : std::min(request.image_width(), config.image_width);
  return resolved;
}

WatchRpcs::WatchRpcs(WatchConfig config, stream::Streams& streams, StreamWatchers& watchers)
    : config_(std::move(config)), streams_(streams), watchers_(watchers) {}

core::Status WatchRpcs::CheckEnabled() const {
  if (config_.enabled) return absl::OkStatus();
  return absl::FailedPreconditionError(
      "watching streams is off on this server: its config must set watch.enabled "
      "(docs/configuration.md)");
}

core::Status WatchRpcs::ListStreams(pmf::v1::ListStreamsResponse* response) {
  PMF_RETURN_IF_ERROR(CheckEnabled());
  for (const stream::StreamSummary& summary : streams_.Summaries()) {
    pmf::v1::StreamSummary* line = response->add_streams();
    line->set_stream_id(summary.id);
    line->set_tracks(summary.tracks);
    line->set_frames(summary.frames);
    if (summary.last_frame_ms > 0) {
      *line->mutable_last_frame() = TimeUtil::MillisecondsToTimestamp(summary.last_frame_ms);
    }
  }
  return absl::OkStatus();
}

core::Status WatchRpcs::WatchStreams(const grpc::ServerContext& context,
                                     const pmf::v1::WatchStreamsRequest& request,
                                     grpc::ServerWriter<pmf::v1::WatchedFrame>* writer) {
  PMF_RETURN_IF_ERROR(CheckEnabled());
  int image_width = 0;
  PMF_ASSIGN_OR_RETURN(WatchRequest resolved, ResolveWatchRequest(request, config_, &image_width));
  // One stream named: it lives on the server its id hashes to, as for the
  // other stream calls. Several or none: this server's streams, whichever
  // server the balancer picked (docs/console.md).
  if (request.stream_ids_size() == 1) {
    PMF_RETURN_IF_ERROR(
        CheckStreamRoute(context, request.stream_ids(0), streams_.config().fleet_routing));
  }
  PMF_ASSIGN_OR_RETURN(const std::shared_ptr<StreamWatcher> watcher,
                       watchers_.Attach(std::move(resolved)));
  const IdleSchedulingScope yield_to_the_streams;
  while (!context.IsCancelled()) {
    PMF_ASSIGN_OR_RETURN(std::optional<WatchedItem> item, watcher->Next(kCancelPoll));
    if (item) PMF_RETURN_IF_ERROR(Send(*item, image_width, writer));
  }
  return absl::CancelledError("the client cancelled the call");
}

core::Status WatchRpcs::Send(const WatchedItem& item, int image_width,
                             grpc::ServerWriter<pmf::v1::WatchedFrame>* writer) {
  pmf::v1::WatchedFrame frame;
  frame.set_stream_id(item.frame->stream_id());
  frame.set_frame_number(item.frame->frame_number());
  *frame.mutable_analysis() = item.frame->analysis();
  for (const pmf::v1::SocialEvent& event : item.events) *frame.add_events() = event;
  frame.set_dropped_frames(item.dropped_frames);
  if (image_width > 0) {
    PMF_ASSIGN_OR_RETURN(const std::shared_ptr<const WatchedStreamFrame::Jpeg> jpeg,
                         item.frame->JpegAt(image_width));
    frame.set_jpeg(jpeg->bytes);
    frame.set_jpeg_width(jpeg->width);
    frame.set_jpeg_height(jpeg->height);
  }
  if (!writer->Write(frame)) return absl::CancelledError("the client stopped reading");
  return absl::OkStatus();
}

}  // namespace pmf::server
