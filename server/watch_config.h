// The operators' view of the streams: ListStreams and WatchStreams
// (docs/api.md, docs/console.md), off unless configured.
#pragma once

#include "pmf/core/status.h"

namespace pmf::server {

struct WatchConfig {
  // Off by default: a watcher sees every camera's images, which whoever
  // deploys the robot must choose to expose; both RPCs answer
  // FAILED_PRECONDITION naming this key until then.
  bool enabled = false;
  // WatchStreams calls at once; one more is RESOURCE_EXHAUSTED. Each holds a
  // server thread and at most one frame per stream: 4 is a console's live
  // page, its tracks page and two operators' tools.
  int max_watchers = 4;
  // [frames/s] per stream and watcher, the cap of WatchStreamsRequest.max_fps:
  // the "a few fps" live view, which follows people walking while
  // costing each watcher a sixth of a 30 fps stream's encodes and bytes.
  double max_fps = 5.0;
  // [px] width of the watched JPEGs, the cap of
  // WatchStreamsRequest.image_width: 480 shows the faces and boxes of a
  // 640x480 robot camera nearly as sent, at about half its pixels.
  int image_width = 480;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("enabled", enabled);
    f("max_watchers", max_watchers);
    f("max_fps", max_fps);
    f("image_width", image_width);
  }
  core::Status Validate() const;
};

}  // namespace pmf::server
