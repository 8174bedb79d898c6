// Keeps the pipeline from going cold between requests: whenever no analysis
// has ended for `idle`, a background thread runs Pipeline::WarmUp (one
// synthetic frame, ~30-100 ms of one core here), so a robot that looks away
// for a minute does not wait for a cold first frame. The issue-18 report saw
// the first frame after 5-90 s idle take 2-6x a warm one on another machine;
// on this project's it did not (pmf-bench --serving prints both with and
// without this), so it is off by default (pose.keep_warm_idle_ms). A warm-up
// frame may hold one pose network while a request arrives: that request
// waits at most one warm-up.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "pmf/pipeline/pipeline.h"

namespace pmf::server {

class KeepWarm {
 public:
  // `pipeline` outlives this; idle 0 (or a null pipeline) = off, no thread.
  KeepWarm(pipeline::Pipeline* pipeline, std::chrono::milliseconds idle);
  // Stops the thread, after a warm-up in progress.
  ~KeepWarm();
  KeepWarm(const KeepWarm&) = delete;
  KeepWarm& operator=(const KeepWarm&) = delete;

  // Warm-ups run so far (for tests and the log).
  int warm_ups() const;

 private:
  void Run();

  pipeline::Pipeline* const pipeline_;
  const std::chrono::milliseconds idle_;
  mutable std::mutex mutex_;
  std::condition_variable stop_requested_;
  bool stop_ = false;  // guarded by mutex_
  int warm_ups_ = 0;   // guarded by mutex_
  std::thread thread_;
};

}  // namespace pmf::server
