// Streams as a robot's behaviour sends them, for the serving scenarios: the
// frames (vtest.avi walkers, a camera panning across a photo of faces) and
// lock-step StreamAnalyze clients, one or several at once.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pmf/v1/people_service.grpc.pb.h"
#include "server_process.h"

namespace pmf::bench {

// The first `count` frames of vtest.avi (768x576) at 640x480, as JPEG; empty
// without the video.
std::vector<std::string> VideoJpegs(int count);

// `count` 640x480 windows of face-api sample2.jpg (three women on a sofa)
// scaled to 1000 px wide, 4 px apart, panning right then back: three faces
// of 60-80 px that move through the frame, the leftmost leaving and coming
// back (tests/server/speed_integration_test.cc pans the same way, one way).
std::vector<std::string> PanAcrossSofaJpegs(int count);

struct StreamRun {
  std::vector<double> latency_ms;                       // per frame, client-measured
  double wall_ms = 0;                                   // first write to last read
  std::map<std::string, std::vector<double>> stage_ms;  // the server's timings
  int people = 0;
  int carried = 0;  // carried results over all people and frames
  bool ok = false;
};

// One StreamAnalyze call, lock-step: each frame is sent when the previous
// answer has arrived, as a behaviour that acts on every answer would. The
// first `skip_frames` answers are not measured.
StreamRun RunStream(pmf::v1::PeopleManagement::Stub& stub, const std::vector<std::string>& jpegs,
                    const std::string& stream_id, bool recompute_all, int skip_frames = 0);

double FramesPerSecond(const StreamRun& run);

// `count` concurrent streams of the same frames, each on its own channel;
// total frames per second over all of them, nullopt if one failed.
std::optional<double> ConcurrentFps(const ServerProcess& server,
                                    const std::vector<std::string>& jpegs, int count,
                                    bool recompute_all, const std::string& stream_prefix);

}  // namespace pmf::bench
