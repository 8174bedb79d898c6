// The hub between the streams a robot sends and the operators watching them
// (WatchStreams, docs/api.md). A stream's call publishes each analysed frame
// and returns at once: with nobody watching that costs one atomic load; with
// watchers it hands a shared frame (the decoded image by reference, a copy of
// the response) to each matching watcher and wakes it. Everything slow, the
// rate limit's waits, the downscale, the JPEG and the gRPC write, happens on
// the watcher's own call thread, so a watcher can never slow a stream.
//
// A watcher keeps, per stream, only the newest frame it has not sent yet:
// a live view wants the freshest image, and a frame replaced while the
// watcher was free to send it counts as dropped (WatchedFrame.dropped_frames),
// one replaced while the rate limit held it back does not. Social events
// are kept in order until sent, none lost to either.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// One analysed frame of a stream as its client got it, shared by every
// watcher. The image is the decoded frame itself (cv::Mat counts references;
// nobody writes to it after the analysis); its JPEG is made per width by the
// first watcher wanting that width and shared with the others.
class WatchedStreamFrame {
 public:
  struct Jpeg {
    std::string bytes;
    int width = 0;   // [px]
    int height = 0;  // [px]
  };

  WatchedStreamFrame(std::string stream_id, std::int64_t frame_number, cv::Mat bgr,
                     pmf::v1::AnalyzeResponse analysis);

  const std::string& stream_id() const { return stream_id_; }
  std::int64_t frame_number() const { return frame_number_; }  // [frames] 1-based
  const pmf::v1::AnalyzeResponse& analysis() const { return analysis_; }

  // The image at most `max_width` px wide (never upscaled, the aspect ratio
  // kept) as a JPEG; encoded once per width. INTERNAL when OpenCV fails.
  core::StatusOr<std::shared_ptr<const Jpeg>> JpegAt(int max_width) const;

 private:
  const std::string stream_id_;
  const std::int64_t frame_number_;
  const cv::Mat bgr_;
  const pmf::v1::AnalyzeResponse analysis_;
  mutable std::mutex jpeg_mutex_;  // held while encoding: a second watcher waits, not re-encodes
  mutable std::map<int, std::shared_ptr<const Jpeg>> jpegs_;  // by requested width
};

// What one watcher sends next of one stream.
struct WatchedItem {
  std::shared_ptr<const WatchedStreamFrame> frame;
  // Every social event of the stream since this watcher's previous item of
  // it, this frame's included, in order.
  std::vector<pmf::v1::SocialEvent> events;
  int dropped_frames = 0;  // [frames] replaced while this watcher could have sent them
};

// What a watcher asked for, already checked against the server's limits.
struct WatchRequest {
  std::set<std::string, std::less<>> stream_ids;  // empty = every stream
  double max_fps = 5.0;                           // [frames/s] per stream, > 0
};

// [events] A watcher this many social events of one stream behind (it has
// not sent for a long while: vtest's 8 walkers make ~1 event a frame) is
// ended rather than let its memory grow or lose an event.
inline constexpr std::size_t kMaxPendingEventsPerStream = 4096;

// One WatchStreams call's side of the hub. Thread-safe: the hub offers
// frames from the streams' threads, the call takes them on its own.
class StreamWatcher {
 public:
  explicit StreamWatcher(WatchRequest request);

  // The next frame due (rate limit: one per stream per 1/max_fps, the one
  // waiting longest first), waiting at most `timeout`: nullopt when none
  // came due by then. UNAVAILABLE once the hub closed (server shutdown),
  // RESOURCE_EXHAUSTED once this watcher fell kMaxPendingEventsPerStream
  // events behind.
  core::StatusOr<std::optional<WatchedItem>> Next(std::chrono::milliseconds timeout);

 private:
  friend class StreamWatchers;
  using Clock = std::chrono::steady_clock;
  struct PerStream {
    std::shared_ptr<const WatchedStreamFrame> newest;  // not sent yet
    Clock::time_point newest_at;                       // when it came
    std::vector<pmf::v1::SocialEvent> events;          // not sent yet
    int dropped = 0;
    Clock::time_point next_due;  // the rate limit's earliest next send
  };

  bool Watches(std::string_view stream_id) const;
  // Never blocks beyond this watcher's short critical sections.
  void Offer(const std::shared_ptr<const WatchedStreamFrame>& frame, Clock::time_point now);
  void Close();
  // The stream whose frame is due and has waited longest; end() if none.
  std::map<std::string, PerStream, std::less<>>::iterator DueLocked(Clock::time_point now);
  // Forgets streams with nothing pending and no rate limit left to apply.
  void PruneLocked(Clock::time_point now);
  // When the next pending frame comes due; nullopt when none is pending.
  std::optional<Clock::time_point> NextDueLocked() const;

  const WatchRequest request_;
  const Clock::duration period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, PerStream, std::less<>> streams_;
  bool closed_ = false;
  std::string overflowed_;  // the stream it fell behind on; empty = not
};

// The server's watchers. Owned by the people service; outlives the calls.
class StreamWatchers {
 public:
  explicit StreamWatchers(int max_watchers);

  // A watcher attached until the returned pointer's last copy goes.
  // RESOURCE_EXHAUSTED at max_watchers attached, UNAVAILABLE after Close.
  core::StatusOr<std::shared_ptr<StreamWatcher>> Attach(WatchRequest request);

  // One atomic load: whether publishing can reach anyone.
  bool AnyAttached() const { return attached_.load(std::memory_order_relaxed) > 0; }

  // Hands a frame of `stream_id` to each watcher of that stream and returns
  // without waiting for any. `make` builds the frame, only when one wants it.
  void Publish(std::string_view stream_id,
               const std::function<std::shared_ptr<const WatchedStreamFrame>()>& make);

  // Ends every watcher (their Next returns UNAVAILABLE at once) and refuses
  // new ones: the server is shutting down. Idempotent.
  void Close();

 private:
  void Detach(StreamWatcher* watcher);

  const int max_watchers_;
  std::atomic<int> attached_{0};
  std::mutex mutex_;  // guards watchers_ and closed_; taken before a watcher's
  std::vector<StreamWatcher*> watchers_;
  bool closed_ = false;
};

}  // namespace pmf::server
