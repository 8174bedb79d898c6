#include "stream_watcher.h"

#include <algorithm>
#include <utility>

#include <spdlog/spdlog.h>

#include "client_rpc.h"

namespace pmf::console {

StreamWatcher::StreamWatcher(std::shared_ptr<grpc::Channel> channel, StreamWatcherOptions options,
                             WatchedStreams& streams)
    : stub_(pmf::v1::PeopleManagement::NewStub(std::move(channel))),
      options_(std::move(options)),
      streams_(streams) {
  thread_ = std::thread([this] { Run(); });
}

StreamWatcher::~StreamWatcher() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    if (open_call_ != nullptr) open_call_->TryCancel();
  }
  wake_.notify_all();
  thread_.join();
}

WatchState StreamWatcher::State() const {
  std::lock_guard lock(mutex_);
  return state_;
}

grpc::Status StreamWatcher::WatchOnce(bool& answered) {
  grpc::ClientContext context;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return grpc::Status::CANCELLED;
    open_call_ = &context;
  }
  pmf::v1::WatchStreamsRequest request;  // no stream_ids: every stream, new ones too
  request.set_max_fps(options_.max_fps);
  request.set_image_width(options_.image_width);
  std::unique_ptr<grpc::ClientReader<pmf::v1::WatchedFrame>> reader =
      stub_->WatchStreams(&context, request);
  {
    std::lock_guard lock(mutex_);
    state_.watching = true;
  }
  pmf::v1::WatchedFrame frame;
  while (reader->Read(&frame)) {
    answered = true;
    streams_.Record(std::move(frame));
    frame.Clear();
  }
  grpc::Status status = reader->Finish();
  std::lock_guard lock(mutex_);
  open_call_ = nullptr;
  state_.watching = false;
  state_.error = client::DescribeFailure(options_.server, status);
  return status;
}

bool StreamWatcher::WaitBeforeRetry(std::chrono::duration<double> wait) {
  std::unique_lock lock(mutex_);
  return !wake_.wait_for(lock, wait, [this] { return stopping_; });
}

void StreamWatcher::Run() {
  double backoff_s = options_.initial_backoff_s;
  while (true) {
    bool answered = false;
    const grpc::Status status = WatchOnce(answered);
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    // A call that sent frames was healthy: its end starts the backoff again.
    if (answered) backoff_s = options_.initial_backoff_s;
    spdlog::warn("pmf-console: WatchStreams ended ({}); calling again in {:.1f} s",
                 client::DescribeFailure(options_.server, status), backoff_s);
    if (!WaitBeforeRetry(std::chrono::duration<double>(backoff_s))) return;
    backoff_s = std::min(backoff_s * 2, options_.max_backoff_s);
  }
}

}  // namespace pmf::console
