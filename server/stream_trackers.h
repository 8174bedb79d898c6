// One people tracker per camera stream (AnalyzeRequest.stream_id), created on
// first use and dropped after an idle time, with the latest proto Person of
// every track (TrackedPerson.last_seen_as, what FindPeople and DescribePerson
// read). The tracker itself knows nothing of protos.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/tracking/tracker.h"
#include "pmf/v1/people.pb.h"
#include "server/social_events.h"

namespace pmf::server {

struct StreamTrackersConfig {
  tracking::TrackerConfig tracker;
  // [s] A stream nobody analysed for this long is dropped with its tracks:
  // longer than the longest forgetting time (VIP, 600 s), so expiry never
  // forgets someone the curve would still keep.
  double idle_expiry_s = 900.0;
  // Streams at once; one more is RESOURCE_EXHAUSTED (a client inventing a
  // new stream_id per frame must not grow memory without bound).
  int max_streams = 64;
  // What a stream's frames may carry from the frame before (faces).
  pipeline::ReuseConfig reuse;
  // Engagement zones and waving of the tracked people (social_events.h).
  SocialConfig social;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Section("tracking", tracker);
    f("tracking.idle_stream_expiry_s", idle_expiry_s);
    f("tracking.max_streams", max_streams);
    f.Section("reuse", reuse);
    f.Section("social", social);
  }
  core::Status Validate() const;
};

// A stream's tracker and what the service keeps next to it. Used only under
// the stream's lock (StreamTrackers::With).
struct StreamState {
  tracking::Tracker tracker;
  std::map<std::string, pmf::v1::Person, std::less<>> last_seen_as;  // by track id
  std::int64_t last_used_ms = 0;                                     // [ms] server clock
  SocialEvents social;                                               // zones and waving per track
  // The pipeline reads and writes it outside the stream's lock (it has its
  // own): shared, so a stream dropped meanwhile does not pull it away.
  std::shared_ptr<pipeline::StreamMemory> memory;
  StreamState(const tracking::TrackerConfig& tracker_config,
              const pipeline::ReuseConfig& reuse_config)
      : tracker(tracker_config), memory(std::make_shared<pipeline::StreamMemory>(reuse_config)) {}
};

class StreamTrackers {
 public:
  explicit StreamTrackers(StreamTrackersConfig config);

  // Runs `fn` on the stream's state under its lock. `create`: make the stream
  // if it does not exist (Analyze); else NOT_FOUND naming the stream
  // (queries). INVALID_ARGUMENT for an empty or over-long id,
  // RESOURCE_EXHAUSTED at max_streams. Drops idle streams first.
  core::Status With(std::string_view stream_id, bool create, std::int64_t server_now_ms,
                    const std::function<core::Status(StreamState&)>& fn);

  // Forgets the stream and its tracks now (a call in flight on it keeps its
  // state until it returns). Unknown ids are ignored.
  void Drop(std::string_view stream_id);

  int size() const;
  const StreamTrackersConfig& config() const { return config_; }

 private:
  struct Entry {
    std::mutex mutex;
    StreamState state;
    explicit Entry(const StreamTrackersConfig& config) : state(config.tracker, config.reuse) {}
  };
  void DropIdleLocked(std::int64_t server_now_ms);

  const StreamTrackersConfig config_;
  mutable std::mutex mutex_;  // guards streams_ (not the entries' contents)
  std::map<std::string, std::shared_ptr<Entry>, std::less<>> streams_;
};

// [bytes] Longest stream_id accepted.
inline constexpr std::size_t kMaxStreamIdBytes = 128;

// INVALID_ARGUMENT for a stream_id over kMaxStreamIdBytes (empty is fine
// here: whether one is required depends on the call).
core::Status ValidateStreamIdLength(std::string_view stream_id);

}  // namespace pmf::server
