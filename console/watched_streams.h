// What the console knows of each watched stream: its newest WatchedFrame and
// a bounded timeline of its social events. Filled by StreamWatcher's thread,
// read by the pages' handlers; no gRPC here.
#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pmf/v1/people_service.pb.h"

namespace pmf::console {

struct WatchedStreamsLimits {
  // [events] kept per stream, oldest dropped first: a stream's zone, waving
  // and looking changes of the last minutes at a busy entrance (vtest.avi's
  // 60 frames give ~40).
  std::size_t events_per_stream = 500;
  // [streams] kept; the one updated longest ago goes first. A server's
  // streams are a robot's cameras, a fleet's a few dozen.
  std::size_t streams = 64;
};

class WatchedStreams {
 public:
  explicit WatchedStreams(WatchedStreamsLimits limits = {}) : limits_(limits) {}

  // Keeps `frame` as its stream's newest (one watch call sends a stream's
  // frames in order) and appends its events to the stream's timeline.
  void Record(pmf::v1::WatchedFrame frame);
  // nullptr when the stream sent nothing yet.
  std::shared_ptr<const pmf::v1::WatchedFrame> Latest(const std::string& stream_id) const;
  // Oldest first.
  std::vector<pmf::v1::SocialEvent> Timeline(const std::string& stream_id) const;
  // Every stream that sent a frame, most recently updated first.
  std::vector<std::string> StreamIds() const;

 private:
  struct Stream {
    std::shared_ptr<const pmf::v1::WatchedFrame> latest;
    std::deque<pmf::v1::SocialEvent> events;
    long long updated = 0;  // Record() count when last updated
  };

  WatchedStreamsLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, Stream> streams_;
  long long records_ = 0;
};

}  // namespace pmf::console
