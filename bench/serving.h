// The serving scenarios of pmf-bench (issue 7): a real pmf-server process
// measured from gRPC clients on loopback, each scenario in the fast mode (a
// stream carries still-valid results between frames) and in the
// full-recompute mode (AnalyzeRequest.recompute_all) of the same server:
//   start-up        spawn to health SERVING
//   Analyze cold    one-off 640x480 photos of 2-3 people, faces unknown
//   Analyze warm    the same photos repeated on a stream whose tracks settled
//   stream          300 frames of vtest.avi at 640x480, one client, lock-step
//   faces stream    300 frames panning across face-api sample2 (three faces)
//   streams x2, x4  the same video on 2 and 4 concurrent streams
//   watched stream  the video with no watcher and with 3 WatchStreams calls
//                   attached, on a server with watch.enabled (watched_stream.h)
//   threading       2 and 4 streams on servers in other threading
//                   configurations, against the default (stream_threading.h)
//   memory          the server's resident set, peak and now
#pragma once

#include <string>

namespace pmf::bench {

struct ServingOptions {
  std::string server_binary;    // pmf-server; empty = next to pmf-bench
  std::string server_config;    // --config of the server; empty = its defaults
  int stream_frames = 300;      // frames of vtest.avi per stream
  int runs = 10;                // passes over the photos (cold and warm Analyze)
  int threading_rounds = 2;     // rounds of the threading comparison (stream_threading.h)
  bool threading_only = false;  // --threading-only: that comparison alone
  bool watched_only = false;    // --watched-only: the watched-stream rows alone
  // The first-frame rows at the end (first_frames.h); their idle waits take
  // minutes, which the bench smoke test (tests/bench) cannot spend.
  bool first_frames = true;
};

// Prints the scenario rows and ratios; returns the process exit code.
int RunServingScenarios(const ServingOptions& options);

}  // namespace pmf::bench
