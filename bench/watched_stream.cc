#include "watched_stream.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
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
// Frames of each kind: this many times the video.
constexpr std::size_t kRounds = 2;
// A block's frames at the least (a short --stream-frames run).
constexpr std::size_t kMinBlockFrames = 5;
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
  // Cancels the call; true when it ran until then. A watcher that received
  // nothing in its block is not a failure: it runs under SCHED_IDLE
  // (server/watch_rpcs.cc), so on a machine busy with other work (ctest's
  // load test beside the smoke run) it may be starved for a short block;
  // "watchers received" says how many frames came.
  bool Stop() {
    context_.TryCancel();
    thread_.join();
    if (status_.error_code() != grpc::StatusCode::CANCELLED) {
      std::fprintf(stderr, "pmf-bench: WatchStreams: %s\n", status_.error_message().c_str());
      return false;
    }
    return true;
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

// One StreamAnalyze call sent frame by frame, each when the previous answer
// has come (as RunStream does, stream_client.h), kept open between blocks.
class LockStepStream {
 public:
  LockStepStream(pmf::v1::PeopleManagement::Stub& stub, const std::string& stream_id)
      : stream_id_(stream_id), stream_(stub.StreamAnalyze(&context_)) {}
  // The frame's latency [ms]; nullopt when the call broke.
  std::optional<double> Send(const std::string& jpeg) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(jpeg);
    request.set_stream_id(stream_id_);
    pmf::v1::AnalyzeResponse response;
    const auto sent = Clock::now();
    if (!stream_->Write(request) || !stream_->Read(&response)) return std::nullopt;
    return MillisecondsSince(sent);
  }
  bool Finish() {
    stream_->WritesDone();
    const grpc::Status status = stream_->Finish();
    if (!status.ok())
      std::fprintf(stderr, "pmf-bench: stream: %s\n", status.error_message().c_str());
    return status.ok();
  }

 private:
  const std::string stream_id_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<pmf::v1::AnalyzeRequest, pmf::v1::AnalyzeResponse>>
      stream_;
};

// The watchers of the blocks with watchers, attached across consecutive ones.
class WatcherSet {
 public:
  explicit WatcherSet(const ServerProcess& server) : server_(server) {}
  void Attach() {
    if (!attached_.empty()) return;
    for (int w = 0; w < kWatchers; ++w) attached_.push_back(std::make_unique<Watcher>(server_));
    std::this_thread::sleep_for(kAttachWait);
  }
  // Stops them and adds what they received; false when one failed.
  bool Detach(Watched* into) {
    if (attached_.empty()) return true;
    bool ok = true;
    for (const auto& watcher : attached_) {
      ok = watcher->Stop() && ok;
      into->frames += watcher->frames();
      into->bytes += watcher->bytes();
      into->dropped += watcher->dropped();
    }
    attached_.clear();
    // The server sees a cancelled watcher at its next look (every 100 ms,
    // server/watch_rpcs.cc) and frees its slot then: the next block's
    // watchers would otherwise find watch.max_watchers taken.
    std::this_thread::sleep_for(kAttachWait);
    return ok;
  }

 private:
  const ServerProcess& server_;
  std::vector<std::unique_ptr<Watcher>> attached_;
};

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
  // Blocks of a sixth of the video, with and without watchers in the order
  // none, watched, watched, none, ...: over 12 blocks each sixth of the
  // video is sent once each way, and a load that drifts over seconds falls
  // on both alike.
  const std::size_t block = std::max<std::size_t>(kMinBlockFrames, video.size() / 6);
  const std::size_t blocks = kRounds * 2 * video.size() / block;
  LockStepStream stream(*stub, "bench-watched");
  WatcherSet watchers(*server);
  Watched none, watched;
  std::size_t frame = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const bool with_watchers = b % 4 == 1 || b % 4 == 2;
    if (with_watchers) {
      watchers.Attach();
    } else if (!watchers.Detach(&watched)) {
      return false;
    }
    for (std::size_t i = 0; i < block; ++i, ++frame) {
      const std::optional<double> latency_ms = stream.Send(video[frame % video.size()]);
      if (!latency_ms) {
        std::fprintf(stderr, "pmf-bench: the watched stream failed\n");
        return false;
      }
      (with_watchers ? watched : none).latency_ms.push_back(*latency_ms);
    }
  }
  if (!watchers.Detach(&watched) || !stream.Finish()) return false;
  const Summary alone = Summarise(none.latency_ms);
  const Summary seen = Summarise(watched.latency_ms);
  std::printf(
      "watched stream: vtest 640x480 (fast), one stream, %zu blocks of %zu frames with and "
      "without watchers, alternated; %d WatchStreams calls with the defaults (every stream, "
      "watch.max_fps, watch.image_width)\n",
      blocks, block, kWatchers);
  std::printf("%s\n", FormatHeader().c_str());
  std::printf("%s\n", FormatRow("vtest stream, per frame, no watcher", alone).c_str());
  std::printf("%s\n", FormatRow("vtest stream, per frame, 3 watchers", seen).c_str());
  std::printf("watchers received %d frames, %.0f KB a frame, %d dropped\n", watched.frames,
              watched.frames > 0 ? watched.bytes / 1024.0 / watched.frames : 0.0, watched.dropped);
  std::printf("ratio stream latency 3 watchers / no watcher (median, target <= 1.05): %.3f\n",
              alone.median > 0 ? seen.median / alone.median : 0.0);
  return true;
}

}  // namespace pmf::bench
