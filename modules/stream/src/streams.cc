#include "pmf/stream/streams.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::stream {

// The messages name the server's config keys (tracking.*) and RPCs: they are
// what an operator or a client reads.
core::Status StreamsConfig::Validate() const {
  if (const core::Status status = tracker.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("tracking: ", status.message()));
  }
  if (!std::isfinite(idle_expiry_s) || idle_expiry_s <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("tracking idle_expiry_s must be > 0, got ", idle_expiry_s));
  }
  if (const core::Status status = reuse.Validate(); !status.ok()) return status;
  PMF_RETURN_IF_ERROR(social.Validate());
  if (max_streams < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("tracking max_streams must be >= 1, got ", max_streams));
  }
  return absl::OkStatus();
}

core::Status ValidateStreamIdLength(std::string_view stream_id) {
  if (stream_id.size() <= kMaxStreamIdBytes) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("stream_id is ", stream_id.size(), " bytes, at most ", kMaxStreamIdBytes));
}

Streams::Streams(StreamsConfig config) : config_(std::move(config)) {}

void Streams::DropIdleLocked(std::int64_t server_now_ms) {
  const auto idle_ms = static_cast<std::int64_t>(config_.idle_expiry_s * 1000.0);
  for (auto it = streams_.begin(); it != streams_.end();) {
    // A stream in use right now is not idle; try_lock keeps this cheap.
    std::unique_lock lock(it->second->mutex, std::try_to_lock);
    if (lock.owns_lock() && server_now_ms - it->second->last_used_ms > idle_ms) {
      lock.unlock();
      it = streams_.erase(it);
    } else {
      ++it;
    }
  }
}

core::Status Streams::With(std::string_view stream_id, bool create, std::int64_t server_now_ms,
                           const std::function<core::Status(Stream&)>& fn) {
  if (stream_id.empty()) return absl::InvalidArgumentError("stream_id is required");
  PMF_RETURN_IF_ERROR(ValidateStreamIdLength(stream_id));
  std::shared_ptr<Entry> entry;
  {
    std::lock_guard lock(mutex_);
    DropIdleLocked(server_now_ms);
    const auto found = streams_.find(stream_id);
    if (found != streams_.end()) {
      entry = found->second;
    } else if (!create) {
      return absl::NotFoundError(absl::StrCat("no tracked stream \"", std::string(stream_id),
                                              "\" (send Analyze with this stream_id first)"));
    } else if (static_cast<int>(streams_.size()) >= config_.max_streams) {
      return absl::ResourceExhaustedError(
          absl::StrCat("already ", streams_.size(), " tracked streams (tracking.max_streams); ",
                       "reuse a stream_id or wait for idle streams to expire"));
    } else {
      entry = std::make_shared<Entry>(std::string(stream_id), config_);
      streams_.emplace(std::string(stream_id), entry);
    }
  }
  std::lock_guard lock(entry->mutex);
  entry->last_used_ms = server_now_ms;
  return fn(entry->stream);
}

void Streams::Drop(std::string_view stream_id) {
  std::lock_guard lock(mutex_);
  if (const auto it = streams_.find(stream_id); it != streams_.end()) streams_.erase(it);
}

int Streams::size() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(streams_.size());
}

std::vector<StreamSummary> Streams::Summaries() const {
  std::vector<std::shared_ptr<Entry>> entries;
  {
    std::lock_guard lock(mutex_);
    entries.reserve(streams_.size());
    for (const auto& [id, entry] : streams_) entries.push_back(entry);
  }
  std::vector<StreamSummary> summaries;
  summaries.reserve(entries.size());
  for (const std::shared_ptr<Entry>& entry : entries) {
    std::lock_guard lock(entry->mutex);
    const Stream& stream = entry->stream;
    summaries.push_back({.id = stream.id(),
                         .tracks = static_cast<int>(stream.Tracks().size()),
                         .frames = stream.frames(),
                         .last_frame_ms = stream.last_frame_ms()});
  }
  std::stable_sort(summaries.begin(), summaries.end(),
                   [](const StreamSummary& a, const StreamSummary& b) {
                     return a.last_frame_ms > b.last_frame_ms;
                   });
  return summaries;
}

}  // namespace pmf::stream
