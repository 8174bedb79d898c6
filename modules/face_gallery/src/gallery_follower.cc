#include "pmf/face_gallery/gallery_follower.h"

#include <optional>
#include <utility>

namespace pmf::face_gallery {
namespace {

// [ms] The pause after a failed round: a database that is down answers at
// once, and without a pause the thread would spin on it.
constexpr int kRetryAfterFailureMs = 250;

}  // namespace

GalleryFollower::GalleryFollower(Gallery& gallery, HealthCallback on_health)
    : gallery_(gallery), on_health_(std::move(on_health)), thread_([this] { Run(); }) {}

GalleryFollower::~GalleryFollower() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  stop_signal_.notify_all();
  thread_.join();
}

void GalleryFollower::Run() {
  std::optional<absl::StatusCode> reported;
  auto last_catch_up = std::chrono::steady_clock::time_point{};
  while (true) {
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
    }
    const core::Status state = Round(last_catch_up);
    if (on_health_ && reported != state.code()) on_health_(state);
    reported = state.code();
    if (!state.ok() && !SleepUnlessStopped(std::chrono::milliseconds(kRetryAfterFailureMs))) {
      return;
    }
  }
}

core::Status GalleryFollower::Round(std::chrono::steady_clock::time_point& last_catch_up) {
  const core::StatusOr<bool> woke =
      gallery_.store().WaitForChange(std::chrono::milliseconds(kChangeWaitMs));
  if (!woke.ok()) return woke.status();
  const auto now = std::chrono::steady_clock::now();
  if (!*woke && now - last_catch_up < std::chrono::milliseconds(kCatchUpEveryMs) &&
      gallery_.loaded()) {
    return gallery_.Health();
  }
  last_catch_up = now;
  return gallery_.CatchUp();
}

bool GalleryFollower::SleepUnlessStopped(std::chrono::milliseconds duration) {
  std::unique_lock lock(mutex_);
  return !stop_signal_.wait_for(lock, duration, [this] { return stop_; });
}

}  // namespace pmf::face_gallery
