// A server's camera streams (AnalyzeRequest.stream_id): one Stream each,
// created on first use and dropped after an idle time, at most max_streams
// at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/stream/social_events.h"
#include "pmf/stream/stream.h"
#include "pmf/tracking/tracker.h"

namespace pmf::stream {

struct StreamsConfig {
  tracking::TrackerConfig tracker;
  // [s] A stream nobody analysed for this long is dropped with its tracks:
  // longer than the longest forgetting time (VIP, 600 s), so expiry never
  // forgets someone the curve would still keep.
  double idle_expiry_s = 900.0;
  // Streams at once; one more is RESOURCE_EXHAUSTED (a client inventing a
  // new stream_id per frame must not grow memory without bound).
  int max_streams = 64;
  // This server is one of a fleet behind a load balancer (issue 22,
  // server/stream_route.h): a call naming a stream_id must carry it as the
  // gRPC metadata pmf-stream-id, which the balancer hashes to pick the server
  // holding the stream's tracks; one without it is FAILED_PRECONDITION.
  bool fleet_routing = false;
  // What a stream's frames may carry from the frame before (faces).
  pipeline::ReuseConfig reuse;
  // Engagement zones, waving and attention of the tracked people (social_events.h).
  SocialConfig social;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Section("tracking", tracker);
    f("tracking.idle_stream_expiry_s", idle_expiry_s);
    f("tracking.max_streams", max_streams);
    f("tracking.fleet_routing", fleet_routing);
    f.Section("reuse", reuse);
    f.Section("social", social);
  }
  core::Status Validate() const;
};

// What ListStreams shows of one stream.
struct StreamSummary {
  std::string id;
  int tracks = 0;                  // [tracks] alive in its tracker
  std::int64_t frames = 0;         // [frames] analysed since it started
  std::int64_t last_frame_ms = 0;  // [ms] server clock; 0 = no frame yet
};

class Streams {
 public:
  explicit Streams(StreamsConfig config);

  // Runs `fn` on the stream under its lock. `create`: make the stream if it
  // does not exist (Analyze); else NOT_FOUND naming the stream (queries).
  // INVALID_ARGUMENT for an empty or over-long id, RESOURCE_EXHAUSTED at
  // max_streams. Drops idle streams first. `server_now_ms` is the server's
  // clock (idle expiry), not the frames'.
  core::Status With(std::string_view stream_id, bool create, std::int64_t server_now_ms,
                    const std::function<core::Status(Stream&)>& fn);

  // Forgets the stream and its tracks now (a call in flight on it keeps its
  // state until it returns). Unknown ids are ignored.
  void Drop(std::string_view stream_id);

  int size() const;
  // Every stream, most recently analysed first (streams without a frame
  // yet last). Takes each stream's lock in turn, never two at once, and not
  // the registry's while waiting for one: a frame being tracked delays only
  // its own stream's line.
  std::vector<StreamSummary> Summaries() const;
  const StreamsConfig& config() const { return config_; }

 private:
  struct Entry {
    std::mutex mutex;
    Stream stream;
    std::int64_t last_used_ms = 0;  // [ms] server clock
    Entry(std::string id, const StreamsConfig& config)
        : stream(std::move(id), config.tracker, config.reuse, config.social) {}
  };
  void DropIdleLocked(std::int64_t server_now_ms);

  const StreamsConfig config_;
  mutable std::mutex mutex_;  // guards streams_ (not the entries' contents)
  std::map<std::string, std::shared_ptr<Entry>, std::less<>> streams_;
};

// [bytes] Longest stream_id accepted.
inline constexpr std::size_t kMaxStreamIdBytes = 128;

// INVALID_ARGUMENT for a stream_id over kMaxStreamIdBytes (empty is fine
// here: whether one is required depends on the call).
core::Status ValidateStreamIdLength(std::string_view stream_id);

}  // namespace pmf::stream
