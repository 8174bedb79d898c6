#include "server/stream_watchers.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

// JPEG quality of the watched frames: at 480 px, vtest's walkers and their
// boxes stay sharp for a person's eye at a fraction of OpenCV's default
// (95), which roughly doubles the bytes every watcher has to carry.
constexpr int kJpegQuality = 80;

}  // namespace

WatchedStreamFrame::WatchedStreamFrame(std::string stream_id, std::int64_t frame_number,
                                       cv::Mat bgr, pmf::v1::AnalyzeResponse analysis)
    : stream_id_(std::move(stream_id)),
      frame_number_(frame_number),
      bgr_(std::move(bgr)),
      analysis_(std::move(analysis)) {}

core::StatusOr<std::shared_ptr<const WatchedStreamFrame::Jpeg>> WatchedStreamFrame::JpegAt(
    int max_width) const {
  std::lock_guard lock(jpeg_mutex_);
  if (const auto found = jpegs_.find(max_width); found != jpegs_.end()) return found->second;
  if (bgr_.empty() || max_width < 1) {
    return absl::InternalError("the watched frame has no image to encode");
  }
  auto jpeg = std::make_shared<Jpeg>();
  jpeg->width = std::min(max_width, bgr_.cols);
  jpeg->height = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(bgr_.rows) * jpeg->width / bgr_.cols)));
  std::vector<unsigned char> bytes;
  try {
    cv::Mat scaled = bgr_;
    // INTER_AREA: the downscale OpenCV recommends against aliasing.
    if (jpeg->width != bgr_.cols) {
      cv::resize(bgr_, scaled, {jpeg->width, jpeg->height}, 0, 0, cv::INTER_AREA);
    }
    if (!cv::imencode(".jpg", scaled, bytes, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality})) {
      return absl::InternalError("OpenCV did not encode the watched frame as JPEG");
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("encoding the watched frame: ", e.what()));
  }
  jpeg->bytes.assign(bytes.begin(), bytes.end());
  jpegs_.emplace(max_width, jpeg);
  return std::shared_ptr<const Jpeg>(std::move(jpeg));
}

StreamWatcher::StreamWatcher(WatchRequest request)
    : request_(std::move(request)),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / request_.max_fps))) {}

bool StreamWatcher::Watches(std::string_view stream_id) const {
  return request_.stream_ids.empty() || request_.stream_ids.contains(stream_id);
}

void StreamWatcher::Offer(const std::shared_ptr<const WatchedStreamFrame>& frame,
                          Clock::time_point now) {
  // Woken only when the thread has something to do now or a new deadline:
  // a frame that is due, a stream's first frame since its last send (the
  // thread's wait did not know its slot), or the overflow. A rate-limited
  // frame replacing another leaves it asleep until the slot it already
  // waits for; waking it on every frame cost the stream's own thread up to
  // 5 % on the 2 cores (pmf-bench --watched-only, 2026-12-25).
  bool wake = false;
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    PerStream& stream = streams_[frame->stream_id()];
    wake = stream.newest == nullptr || now >= stream.next_due;
    // Due and still unsent: this watcher was busy sending when it could
    // have sent it. Not yet due: the rate limit skips it, uncounted.
    if (stream.newest != nullptr && now >= stream.next_due) ++stream.dropped;
    const auto& events = frame->analysis().events();
    stream.events.insert(stream.events.end(), events.begin(), events.end());
    if (stream.events.size() > kMaxPendingEventsPerStream) {
      overflowed_ = frame->stream_id();
      closed_ = true;
      streams_.clear();
      wake = true;
    } else {
      stream.newest = frame;
      stream.newest_at = now;
    }
  }
  if (wake) wake_.notify_one();
}

void StreamWatcher::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    streams_.clear();
  }
  wake_.notify_one();
}

std::map<std::string, StreamWatcher::PerStream, std::less<>>::iterator StreamWatcher::DueLocked(
    Clock::time_point now) {
  auto due = streams_.end();
  for (auto it = streams_.begin(); it != streams_.end(); ++it) {
    const PerStream& stream = it->second;
    if (stream.newest == nullptr || now < stream.next_due) continue;
    if (due == streams_.end() || stream.newest_at < due->second.newest_at) due = it;
  }
  return due;
}

void StreamWatcher::PruneLocked(Clock::time_point now) {
  std::erase_if(streams_, [now](const auto& entry) {
    const PerStream& stream = entry.second;
    return stream.newest == nullptr && stream.events.empty() && stream.dropped == 0 &&
           now >= stream.next_due;
  });
}

StreamWatcher::Clock::time_point StreamWatcher::NextSlot(Clock::time_point now) const {
  // Slots on the steady clock's grid, the same for every watcher at this
  // rate: watchers of a stream come due together, take the same newest
  // frame and share its JPEG (three watchers encode once, not three times).
  // The first slot at least half a period away: a watcher that took its
  // frame late in a slot still keeps the grid's pace, not skip a slot.
  const Clock::duration earliest = (now + period_ / 2).time_since_epoch();
  const auto slots = (earliest + period_ - Clock::duration(1)) / period_;
  return Clock::time_point(slots * period_);
}

std::optional<StreamWatcher::Clock::time_point> StreamWatcher::NextDueLocked() const {
  std::optional<Clock::time_point> next;
  for (const auto& [id, stream] : streams_) {
    if (stream.newest != nullptr && (!next || stream.next_due < *next)) next = stream.next_due;
  }
  return next;
}

core::StatusOr<std::optional<WatchedItem>> StreamWatcher::Next(std::chrono::milliseconds timeout) {
  const Clock::time_point give_up = Clock::now() + timeout;
  std::unique_lock lock(mutex_);
  while (true) {
    if (!overflowed_.empty()) {
      return absl::ResourceExhaustedError(
          absl::StrCat("this watcher fell over ", kMaxPendingEventsPerStream,
                       " social events behind on stream \"", overflowed_,
                       "\" (it stopped reading); watch again"));
    }
    if (closed_) return absl::UnavailableError("the server is shutting down");
    const Clock::time_point now = Clock::now();
    if (const auto due = DueLocked(now); due != streams_.end()) {
      PerStream& stream = due->second;
      WatchedItem item{.frame = std::move(stream.newest),
                       .events = std::exchange(stream.events, {}),
                       .dropped_frames = std::exchange(stream.dropped, 0)};
      stream.newest = nullptr;
      stream.next_due = NextSlot(now);
      PruneLocked(now);
      return std::optional<WatchedItem>(std::move(item));
    }
    if (now >= give_up) return std::optional<WatchedItem>();
    const std::optional<Clock::time_point> next_due = NextDueLocked();
    wake_.wait_until(lock, next_due ? std::min(*next_due, give_up) : give_up);
  }
}

StreamWatchers::StreamWatchers(int max_watchers) : max_watchers_(max_watchers) {}

core::StatusOr<std::shared_ptr<StreamWatcher>> StreamWatchers::Attach(WatchRequest request) {
  std::lock_guard lock(mutex_);
  if (closed_) return absl::UnavailableError("the server is shutting down");
  if (static_cast<int>(watchers_.size()) >= max_watchers_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("already ", watchers_.size(),
                     " WatchStreams calls (watch.max_watchers); end one or raise the limit"));
  }
  auto* watcher = new StreamWatcher(std::move(request));
  watchers_.push_back(watcher);
  attached_.store(static_cast<int>(watchers_.size()), std::memory_order_relaxed);
  return std::shared_ptr<StreamWatcher>(watcher, [this](StreamWatcher* gone) {
    Detach(gone);
    delete gone;
  });
}

void StreamWatchers::Detach(StreamWatcher* watcher) {
  std::lock_guard lock(mutex_);
  std::erase(watchers_, watcher);
  attached_.store(static_cast<int>(watchers_.size()), std::memory_order_relaxed);
}

void StreamWatchers::Publish(
    std::string_view stream_id,
    const std::function<std::shared_ptr<const WatchedStreamFrame>()>& make) {
  if (!AnyAttached()) return;
  {
    std::lock_guard lock(mutex_);
    if (std::none_of(watchers_.begin(), watchers_.end(),
                     [&](const StreamWatcher* watcher) { return watcher->Watches(stream_id); })) {
      return;
    }
  }
  // The response's copy is made outside the lock: another stream publishing
  // meanwhile does not wait for it.
  const std::shared_ptr<const WatchedStreamFrame> frame = make();
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  for (StreamWatcher* watcher : watchers_) {
    if (watcher->Watches(stream_id)) watcher->Offer(frame, now);
  }
}

void StreamWatchers::Close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  for (StreamWatcher* watcher : watchers_) watcher->Close();
}

}  // namespace pmf::server
