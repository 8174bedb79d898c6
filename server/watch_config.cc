#include "server/watch_config.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

// Past these a watcher would cost a stream's own work: a watched frame for
// every frame of a 30 fps camera several times over, or JPEGs wider than any
// camera a robot carries (an 8K frame is 7680 px).
constexpr double kMaxWatchFps = 60.0;  // [frames/s]
constexpr int kMinImageWidth = 16;     // [px]
constexpr int kMaxImageWidth = 7680;   // [px]
// Each watcher holds a server thread for its whole call.
constexpr int kMaxWatchers = 64;

}  // namespace

core::Status WatchConfig::Validate() const {
  if (max_watchers < 1 || max_watchers > kMaxWatchers) {
    return absl::InvalidArgumentError(absl::StrCat("watch.max_watchers is ", max_watchers,
                                                   "; it must be in [1, ", kMaxWatchers, "]"));
  }
  if (!std::isfinite(max_fps) || max_fps <= 0.0 || max_fps > kMaxWatchFps) {
    return absl::InvalidArgumentError(
        absl::StrCat("watch.max_fps is ", max_fps, "; it must be in (0, ", kMaxWatchFps, "]"));
  }
  if (image_width < kMinImageWidth || image_width > kMaxImageWidth) {
    return absl::InvalidArgumentError(absl::StrCat("watch.image_width is ", image_width,
                                                   "; it must be in [", kMinImageWidth, ", ",
                                                   kMaxImageWidth, "]"));
  }
  return absl::OkStatus();
}

}  // namespace pmf::server
