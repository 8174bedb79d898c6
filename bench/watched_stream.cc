#include "watched_stream.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "bench_stats.h"
#include "server_process.h"
#include "stream_client.h"

namespace pmf::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kWatchers = 3;  // the issue's "3 watchers attached"
// Passes of each kind, alternated (none, watched, watched, none, ...).
constexpr int kRounds = 2;
// Frames before the measured passes: the first of a server are slow
// (first_frames.h) and would fall on the first pass alone.
constexpr std::size_t kWarmUpFrames = 30;
// Time for the watchers' calls to reach the server and attach before the
// stream starts: a frame sent earlier would go unwatched.
constexpr std::chrono::milliseconds kAttachWait{300};

// One WatchStreams call with the defaults (every stream, the server's
// watch.max_fps and watch.image_width), reading everything until stopped.
class Watcher {
 public:
  explicit Watcher(const ServerProcess& server)
      : stub_(pmf::v1::PeopleManagement::NewStub(server.NewChannel())) {
    thread_ = std::thread([this] {
      auto reader = stub_->WatchStreams(&context_, {});
      pmf::v1::WatchedFrame frame;
      while (reader->Read(&frame)) {
        frames_.fetch_add(1);
        bytes_.fetch_add(static_cast<long>(frame.jpeg().size()));
        dropped_.fetch_add(frame.dropped_frames());
      }
      status_ = reader->Finish();
    });
  }
  // Cancels the call; true when it ran until then and received frames.
  bool Stop() {
    context_.TryCancel();
    thread_.join();
    if (status_.error_code() != grpc::StatusCode::CANCELLED) {
      std::fprintf(stderr, "pmf-bench: WatchStreams: %s\n", status_.error_message().c_str());
      return false;
    }
    return frames_.load() > 0;
  }
  int frames() const { return frames_.load(); }
  long bytes() const { return bytes_.load(); }
  int dropped() const { return dropped_.load(); }

 private:
  std::unique_ptr<pmf::v1::PeopleManagement::Stub> stub_;
  grpc::ClientContext context_;
  std::thread thread_;
  std::atomic<int> frames_{0};
  std::atomic<long> bytes_{0};
  std::atomic<int> dropped_{0};
  grpc::Status status_;
};

// The bench's server config with watching on: the given file as it is when
// it has a "watch" section, else with {"enabled": true} added as one.
fs::path WatchingConfig(const std::string& server_config, const fs::path& scratch) {
  std::string text = "{}";
  if (!server_config.empty()) {
    std::ifstream in(server_config);
    std::ostringstream read;
    read << in.rdbuf();
    text = read.str();
  }
  const fs::path path = scratch / "watching.json";
  if (text.find("\"watch\"") == std::string::npos) {
    const std::size_t open = text.find('{');
    const std::size_t next = text.find_first_not_of(" \t\r\n", open + 1);
    const bool empty_object = next != std::string::npos && text[next] == '}';
    text.insert(open + 1, std::string(R"("watch": {"enabled": true})") + (empty_object ? "" : ","));
  }
  std::ofstream(path) << text;
  return path;
}

struct Watched {
  std::vector<double> latency_ms;
  int frames = 0;  // received by all watchers
  long bytes = 0;
  int dropped = 0;
};

// One pass of the video on a fresh stream, with `watchers` calls attached.
bool Pass(const ServerProcess& server, pmf::v1::PeopleManagement::Stub& stub,
          const std::vector<std::string>& video, const std::string& stream_id, int watchers,
          Watched* into) {
  std::vector<std::unique_ptr<Watcher>> attached;
  for (int w = 0; w < watchers; ++w) attached.push_back(std::make_unique<Watcher>(server));
  if (watchers > 0) std::this_thread::sleep_for(kAttachWait);
  const StreamRun run = RunStream(stub, video, stream_id, /*recompute_all=*/false);
  bool ok = run.ok;
  for (const auto& watcher : attached) {
    ok = watcher->Stop() && ok;
    into->frames += watcher->frames();
    into->bytes += watcher->bytes();
    into->dropped += watcher->dropped();
  }
  into->latency_ms.insert(into->latency_ms.end(), run.latency_ms.begin(), run.latency_ms.end());
  // The server sees a cancelled watcher at its next look (every 100 ms,
  // server/watch_rpcs.cc) and frees its slot then: the next pass's watchers
  // would otherwise find watch.max_watchers taken.
  if (watchers > 0) std::this_thread::sleep_for(kAttachWait);
  return ok;
}

}  // namespace

bool PrintWatchedStreamRows(const std::string& server_binary, const std::string& server_config,
                            const fs::path& scratch, const std::vector<std::string>& video) {
  fs::create_directories(scratch);
  const fs::path config = WatchingConfig(server_config, scratch);
  const auto server = ServerProcess::Start(server_binary, config.string(), scratch / "watched");
  if (server == nullptr) {
    std::fprintf(stderr, "pmf-bench: the server with %s did not reach SERVING\n",
                 config.string().c_str());
    return false;
  }
  auto stub = pmf::v1::PeopleManagement::NewStub(server->NewChannel());
  const std::vector<std::string> warm_up(video.begin(),
                                         video.begin() + std::min(video.size(), kWarmUpFrames));
  if (!RunStream(*stub, warm_up, "bench-watched-warm-up", false).ok) return false;
  Watched none, watched;
  for (int round = 0; round < kRounds; ++round) {
    // ABBA: none first in even rounds, watched first in odd ones.
    for (const bool with_watchers : {round % 2 == 1, round % 2 == 0}) {
      const std::string id =
          "bench-watched-" + std::to_string(round) + (with_watchers ? "-watched" : "-alone");
      if (!Pass(*server, *stub, video, id, with_watchers ? kWatchers : 0,
                with_watchers ? &watched : &none)) {
        std::fprintf(stderr, "pmf-bench: the watched stream failed\n");
        return false;
      }
    }
  }
  const Summary alone = Summarise(none.latency_ms);
  const Summary seen = Summarise(watched.latency_ms);
  std::printf(
      "watched stream: vtest 640x480 (fast), %d passes each, alternated; %d WatchStreams calls "
      "with the defaults (every stream, watch.max_fps, watch.image_width)\n",
      kRounds, kWatchers);
  std::printf("%s\n", FormatHeader().c_str());
  std::printf("%s\n", FormatRow("vtest stream, per frame, no watcher", alone).c_str());
  std::printf("%s\n", FormatRow("vtest stream, per frame, 3 watchers", seen).c_str());
  std::printf(
      "watchers received %d frames (%.1f per watcher and pass), %.0f KB a frame, %d dropped\n",
      watched.frames, static_cast<double>(watched.frames) / (kWatchers * kRounds),
      watched.frames > 0 ? watched.bytes / 1024.0 / watched.frames : 0.0, watched.dropped);
  std::printf("ratio stream latency 3 watchers / no watcher (median, target <= 1.05): %.3f\n",
              alone.median > 0 ? seen.median / alone.median : 0.0);
  return true;
}

}  // namespace pmf::bench
