// ListStreams and WatchStreams: the operators' view of the streams other
// clients send (docs/api.md, docs/console.md). The frames come from the
// stream calls through the hub (stream_watchers.h); this side checks the
// request, waits on the hub and writes.
#pragma once

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"
#include "pmf/stream/streams.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server/stream_watchers.h"
#include "server/watch_config.h"

namespace pmf::server {

class WatchRpcs {
 public:
  // `streams` and `watchers` outlive this.
  WatchRpcs(WatchConfig config, stream::Streams& streams, StreamWatchers& watchers);

  // FAILED_PRECONDITION unless watch.enabled.
  core::Status ListStreams(pmf::v1::ListStreamsResponse* response);
  // Writes the watched frames until the client cancels (CANCELLED), the
  // server stops (UNAVAILABLE) or this watcher falls too far behind
  // (RESOURCE_EXHAUSTED). FAILED_PRECONDITION unless watch.enabled;
  // RESOURCE_EXHAUSTED at watch.max_watchers; INVALID_ARGUMENT for a bad
  // request (ResolveWatchRequest). In a fleet, a request naming exactly one
  // stream is held to the call's pmf-stream-id (stream_route.h).
  core::Status WatchStreams(const grpc::ServerContext& context,
                            const pmf::v1::WatchStreamsRequest& request,
                            grpc::ServerWriter<pmf::v1::WatchedFrame>* writer);

 private:
  core::Status CheckEnabled() const;
  // One item as a WatchedFrame, its JPEG `image_width` wide at most (0 = none).
  core::Status Send(const WatchedItem& item, int image_width,
                    grpc::ServerWriter<pmf::v1::WatchedFrame>* writer);

  const WatchConfig config_;
  stream::Streams& streams_;
  StreamWatchers& watchers_;
};

// What a WatchStreams request asks for, under the server's caps: 0 fps or
// width = the server's, more = capped. INVALID_ARGUMENT for a negative or
// non-finite max_fps, a negative image_width, or an empty or over-long
// stream id. `*image_width` is 0 with skip_images.
core::StatusOr<WatchRequest> ResolveWatchRequest(const pmf::v1::WatchStreamsRequest& request,
                                                 const WatchConfig& config, int* image_width);

}  // namespace pmf::server
