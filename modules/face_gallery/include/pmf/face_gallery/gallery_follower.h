// Keeps a Gallery over a shared store up to date with what the other servers
// of a fleet commit (docs/fleet.md): one thread that waits for the store's
// change notification and calls Gallery::CatchUp, and calls it every
// kCatchUpEveryMs regardless, so a notification lost to a network cut or a
// restart of the database only delays a change, never loses it.
//
// It also watches the store's health: `on_health` is called from the thread
// with the state at start and then at each change of state (OK <->
// Unavailable), for the server's health service and its log.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"

namespace pmf::face_gallery {

// [ms] The longest a change waits when its notification is lost. A second:
// a greeting by name a second late is still a greeting, and a query a
// second per server is nothing to the database.
inline constexpr int kCatchUpEveryMs = 1000;
// [ms] How long one wait for a notification lasts: bounds how long stopping
// the follower (server shutdown) takes.
inline constexpr int kChangeWaitMs = 250;

class GalleryFollower {
 public:
  using HealthCallback = std::function<void(const core::Status&)>;
  // Starts the thread; `gallery` must outlive the follower.
  GalleryFollower(Gallery& gallery, HealthCallback on_health);
  // Stops the thread (within kChangeWaitMs plus one CatchUp).
  ~GalleryFollower();
  GalleryFollower(const GalleryFollower&) = delete;
  GalleryFollower& operator=(const GalleryFollower&) = delete;

 private:
  void Run();
  // One round: wait for a change or the period, catch up; the round's state.
  core::Status Round(std::chrono::steady_clock::time_point& last_catch_up);
  // Sleeps `duration` unless stopped first; false once stopped.
  bool SleepUnlessStopped(std::chrono::milliseconds duration);

  Gallery& gallery_;
  HealthCallback on_health_;
  std::mutex mutex_;
  std::condition_variable stop_signal_;
  bool stop_ = false;  // guarded by mutex_
  std::thread thread_;
};

}  // namespace pmf::face_gallery
