// Keeps one WatchStreams call to pmf-server open on a thread of its own and
// records what it sends into WatchedStreams. When the call ends (the server
// restarts, the network drops, watch.enabled is off) it logs why and calls
// again after a backoff that doubles up to a cap.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "pmf/v1/people_service.grpc.pb.h"
#include "watched_streams.h"

namespace pmf::console {

struct StreamWatcherOptions {
  std::string server;     // for the messages: "cannot reach pmf-server at ..."
  double max_fps = 4.0;   // [frames/s] per stream
  int image_width = 640;  // [px]
  // [s] first wait before calling again; doubles to max_backoff_s. 0.5 s
  // rides out a server restart's port rebind without a busy loop; 10 s keeps
  // a console pointed at a stopped server to a log line every 10 s.
  double initial_backoff_s = 0.5;
  double max_backoff_s = 10.0;
};

struct WatchState {
  // A WatchStreams call is open (an idle server sends nothing until a stream
  // analyses a frame; a refused call ends at once, with `error`).
  bool watching = false;
  std::string error;  // why the last call ended; "" before any ended
};

class StreamWatcher {
 public:
  StreamWatcher(std::shared_ptr<grpc::Channel> channel, StreamWatcherOptions options,
                WatchedStreams& streams);
  ~StreamWatcher();  // cancels the open call and joins the thread
  StreamWatcher(const StreamWatcher&) = delete;
  StreamWatcher& operator=(const StreamWatcher&) = delete;

  WatchState State() const;

 private:
  void Run();
  // One WatchStreams call until it ends; its status. `answered`: it sent a frame.
  grpc::Status WatchOnce(bool& answered);
  // False when stopping.
  bool WaitBeforeRetry(std::chrono::duration<double> wait);

  std::unique_ptr<pmf::v1::PeopleManagement::Stub> stub_;
  StreamWatcherOptions options_;
  WatchedStreams& streams_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  grpc::ClientContext* open_call_ = nullptr;  // to cancel it when stopping
  WatchState state_;
  std::thread thread_;
};

}  // namespace pmf::console
