#include "watched_streams.h"

#include <algorithm>
#include <utility>

namespace pmf::console {

void WatchedStreams::Record(pmf::v1::WatchedFrame frame) {
  std::lock_guard lock(mutex_);
  auto found = streams_.find(frame.stream_id());
  if (found == streams_.end() && streams_.size() >= limits_.streams) {
    const auto oldest = std::min_element(streams_.begin(), streams_.end(), [](auto& a, auto& b) {
      return a.second.updated < b.second.updated;
    });
    streams_.erase(oldest);
  }
  Stream& stream = streams_[frame.stream_id()];
  stream.updated = ++records_;
  for (const pmf::v1::SocialEvent& event : frame.events()) {
    stream.events.push_back(event);
    if (stream.events.size() > limits_.events_per_stream) stream.events.pop_front();
  }
  stream.latest = std::make_shared<const pmf::v1::WatchedFrame>(std::move(frame));
}

std::shared_ptr<const pmf::v1::WatchedFrame> WatchedStreams::Latest(
    const std::string& stream_id) const {
  std::lock_guard lock(mutex_);
  const auto found = streams_.find(stream_id);
  return found == streams_.end() ? nullptr : found->second.latest;
}

std::vector<pmf::v1::SocialEvent> WatchedStreams::Timeline(const std::string& stream_id) const {
  std::lock_guard lock(mutex_);
  const auto found = streams_.find(stream_id);
  if (found == streams_.end()) return {};
  return {found->second.events.begin(), found->second.events.end()};
}

std::vector<std::string> WatchedStreams::StreamIds() const {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<long long, std::string>> order;
  for (const auto& [id, stream] : streams_) order.emplace_back(stream.updated, id);
  std::sort(order.rbegin(), order.rend());
  std::vector<std::string> ids;
  for (auto& entry : order) ids.push_back(std::move(entry.second));
  return ids;
}

}  // namespace pmf::console
