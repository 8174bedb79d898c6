#include "server/keep_warm.h"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace pmf::server {

KeepWarm::KeepWarm(pipeline::Pipeline* pipeline, std::chrono::milliseconds idle)
    : pipeline_(pipeline), idle_(idle) {
  if (pipeline_ != nullptr && idle_.count() > 0) thread_ = std::thread([this] { Run(); });
}

KeepWarm::~KeepWarm() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  stop_requested_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int KeepWarm::warm_ups() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return warm_ups_;
}

void KeepWarm::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    // Until the pipeline will have been idle for `idle_`; a request in
    // between moves that point on.
    const auto idle_for = pipeline_->IdleFor();
    const auto wait = std::max<std::chrono::steady_clock::duration>(idle_ - idle_for,
                                                                    std::chrono::milliseconds(1));
    if (stop_requested_.wait_for(lock, wait, [this] { return stop_; })) break;
    if (pipeline_->IdleFor() < idle_) continue;
    lock.unlock();
    const core::Status warmed = pipeline_->WarmUp();
    lock.lock();
    ++warm_ups_;
    if (!warmed.ok()) {
      spdlog::warn("keep-warm frame failed, not trying again: {}", warmed.ToString());
      return;
    }
  }
}

}  // namespace pmf::server
