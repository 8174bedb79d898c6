#include "serving.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench_stats.h"
#include "first_frames.h"
#include "frames.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "pmf/core/paths.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server_process.h"
#include "stream_client.h"
#include "stream_threading.h"
#include "watched_stream.h"

namespace pmf::bench {
namespace {

namespace fs = std::filesystem;
using Stub = pmf::v1::PeopleManagement::Stub;

// Photos of 2-3 people (tests/pose/labels/photos.txt), as 640x480 frames.
const char* const kGroupPhotos[] = {"face-api/sample1.jpg", "face-api/sample2.jpg",
                                    "face-api/sample3.jpg"};
// Repeats of a photo on a stream before its tracks count as settled: the
// tracker confirms a track and the face stage has seen every face by then.
constexpr int kSettleFrames = 10;
constexpr int kWarmFrames = 40;  // repeats measured after settling
// Frames per stream of the threading comparison: 2 rounds x 3 configurations
// x (2 + 4 streams) of them take ~1.5 min at ~45 fps in all.
constexpr std::size_t kThreadingFrames = 100;

std::vector<std::string> GroupPhotoJpegs() {
  std::vector<std::string> jpegs;
  for (const char* file : kGroupPhotos) {
    const cv::Mat image = cv::imread((core::DataDir() / file).string(), cv::IMREAD_COLOR);
    if (image.empty()) return {};
    jpegs.push_back(Jpeg(CameraFrame(image)));
  }
  return jpegs;
}

// Every identity out of the gallery, so the next Analyze meets its faces cold.
bool ForgetAllFaces(Stub& stub) {
  grpc::ClientContext list_context;
  pmf::v1::ListFacesResponse faces;
  if (!stub.ListFaces(&list_context, {}, &faces).ok()) return false;
  for (const auto& face : faces.faces()) {
    grpc::ClientContext context;
    pmf::v1::ForgetFaceRequest request;
    request.set_identity_id(face.identity_id());
    pmf::v1::ForgetFaceResponse response;
    if (!stub.ForgetFace(&context, request, &response).ok()) return false;
  }
  return true;
}

struct ColdRun {
  Summary latency;
  int people = 0;  // over all samples
  int faces_learned = 0;
};

std::optional<ColdRun> TimeColdAnalyze(Stub& stub, const std::vector<std::string>& jpegs,
                                       int runs) {
  std::vector<double> samples;
  ColdRun cold;
  for (int run = 0; run < runs; ++run) {
    for (const std::string& jpeg : jpegs) {
      if (!ForgetAllFaces(stub)) return std::nullopt;
      pmf::v1::AnalyzeResponse response;
      const std::optional<double> latency_ms = TimedAnalyze(stub, jpeg, &response);
      if (!latency_ms) return std::nullopt;
      samples.push_back(*latency_ms);
      cold.people += response.people_size();
      for (const auto& person : response.people()) {
        cold.faces_learned += person.face().learned_now() ? 1 : 0;
      }
    }
  }
  cold.latency = Summarise(samples);
  return cold;
}

// Each photo repeated on its own stream; latencies after the tracks settled.
std::optional<StreamRun> TimeWarmAnalyze(Stub& stub, const std::vector<std::string>& jpegs,
                                         int runs, bool recompute_all) {
  StreamRun all;
  for (int run = 0; run < std::max(1, runs / 5); ++run) {
    for (std::size_t p = 0; p < jpegs.size(); ++p) {
      const std::vector<std::string> repeated(kSettleFrames + kWarmFrames, jpegs[p]);
      const StreamRun one = RunStream(stub, repeated,
                                      "bench-warm-" + std::to_string(run) + "-" +
                                          std::to_string(p) + (recompute_all ? "-full" : "-fast"),
                                      recompute_all, kSettleFrames);
      if (!one.ok) return std::nullopt;
      all.latency_ms.insert(all.latency_ms.end(), one.latency_ms.begin(), one.latency_ms.end());
      all.people += one.people;
      all.carried += one.carried;
      for (const auto& [stage, samples] : one.stage_ms) {
        auto& merged = all.stage_ms[stage];
        merged.insert(merged.end(), samples.begin(), samples.end());
      }
    }
  }
  all.ok = true;
  return all;
}

void PrintStages(const char* title, const StreamRun& run) {
  std::printf("%s: median per frame [ms] of the server's stage timings\n", title);
  for (const auto& [stage, samples] : run.stage_ms) {
    std::printf("  %-28s %8.2f\n", stage.c_str(), Summarise(samples).median);
  }
}

void PrintPair(const char* name, const Summary& fast, const Summary& full) {
  std::printf("%s\n", FormatRow(std::string(name) + " (fast)", fast).c_str());
  std::printf("%s\n", FormatRow(std::string(name) + " (full recompute)", full).c_str());
}

std::string ServerBinary(const ServingOptions& options) {
  if (!options.server_binary.empty()) return options.server_binary;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "pmf-server").string();
}

bool CompareThreading(const ServingOptions& options, const std::string& binary,
                      const fs::path& scratch, const std::vector<std::string>& video) {
  ThreadingComparisonOptions threading;
  threading.server_binary = binary;
  threading.server_config = options.server_config;
  threading.scratch = scratch;
  threading.stream_counts = {2, 4};
  threading.rounds = options.threading_rounds;
  const std::vector<std::string> frames(
      video.begin(), video.begin() + std::min<std::size_t>(video.size(), kThreadingFrames));
  return PrintThreadingComparison(threading, frames);
}

}  // namespace

int RunServingScenarios(const ServingOptions& options) {
  const std::string binary = ServerBinary(options);
  const fs::path threading_scratch = fs::temp_directory_path() / "pmf-bench-threading";
  if (options.threading_only) {
    const std::vector<std::string> video = VideoJpegs(options.stream_frames);
    if (video.empty()) {
      std::fprintf(stderr, "pmf-bench: missing vtest.avi; run scripts/setup\n");
      return 2;
    }
    fs::create_directories(threading_scratch);
    return CompareThreading(options, binary, threading_scratch, video) ? 0 : 1;
  }
  if (options.watched_only) {
    const std::vector<std::string> video = VideoJpegs(options.stream_frames);
    if (video.empty()) {
      std::fprintf(stderr, "pmf-bench: missing vtest.avi; run scripts/setup\n");
      return 2;
    }
    const fs::path scratch = fs::temp_directory_path() / "pmf-bench-watched";
    return PrintWatchedStreamRows(binary, options.server_config, scratch, video) ? 0 : 1;
  }
  const std::vector<std::string> photos = GroupPhotoJpegs();
  const std::vector<std::string> video = VideoJpegs(options.stream_frames);
  const std::vector<std::string> faces_video = PanAcrossSofaJpegs(options.stream_frames);
  if (photos.empty() || video.empty() || faces_video.empty()) {
    std::fprintf(stderr, "pmf-bench: missing photos or vtest.avi; run scripts/setup\n");
    return 2;
  }
  const fs::path scratch = fs::temp_directory_path() / "pmf-bench-serving";

  // Start-up: three fresh servers (empty data dirs), the last one is measured on.
  std::vector<double> startups;
  std::unique_ptr<ServerProcess> server;
  for (int i = 0; i < 3; ++i) {
    server.reset();
    server = ServerProcess::Start(binary, options.server_config,
                                  scratch / ("server" + std::to_string(i)));
    if (server == nullptr) {
      std::fprintf(stderr, "pmf-bench: %s did not reach SERVING\n", binary.c_str());
      return 1;
    }
    startups.push_back(server->startup_ms());
  }
  const double idle_mb = server->ResidentMb("VmRSS");
  auto stub = pmf::v1::PeopleManagement::NewStub(server->NewChannel());

  const auto cold = TimeColdAnalyze(*stub, photos, options.runs);
  const auto warm_fast = TimeWarmAnalyze(*stub, photos, options.runs, false);
  const auto warm_full = TimeWarmAnalyze(*stub, photos, options.runs, true);
  const StreamRun stream_fast = RunStream(*stub, video, "bench-video-fast", false);
  const StreamRun stream_full = RunStream(*stub, video, "bench-video-full", true);
  const StreamRun faces_fast = RunStream(*stub, faces_video, "bench-faces-fast", false);
  const StreamRun faces_full = RunStream(*stub, faces_video, "bench-faces-full", true);
  if (!cold || !warm_fast || !warm_full || !stream_fast.ok || !stream_full.ok || !faces_fast.ok ||
      !faces_full.ok) {
    std::fprintf(stderr, "pmf-bench: a serving scenario failed\n");
    return 1;
  }
  std::map<std::pair<int, bool>, double> concurrent;
  for (const int count : {2, 4}) {
    for (const bool full : {false, true}) {
      const auto fps = ConcurrentFps(*server, video, count, full, "bench");
      if (!fps) {
        std::fprintf(stderr, "pmf-bench: %d concurrent streams failed\n", count);
        return 1;
      }
      concurrent[{count, full}] = *fps;
    }
  }

  std::printf(
      "serving: pmf-server process, gRPC clients on loopback, JPEG q90 encoded beforehand\n");
  std::printf("%s\n", FormatHeader().c_str());
  std::printf("%s\n", FormatRow("start-up, spawn to health SERVING", Summarise(startups)).c_str());
  std::printf("%s\n",
              FormatRow("Analyze cold, 640x480 2-3 people, faces unknown", cold->latency).c_str());
  PrintPair("Analyze warm, settled stream", Summarise(warm_fast->latency_ms),
            Summarise(warm_full->latency_ms));
  PrintPair("vtest 640x480 stream, per frame", Summarise(stream_fast.latency_ms),
            Summarise(stream_full.latency_ms));
  PrintPair("face-api sample2 pan stream, per frame", Summarise(faces_fast.latency_ms),
            Summarise(faces_full.latency_ms));
  std::printf("cold Analyze: %.1f people per photo, %d faces learned over %d calls\n",
              static_cast<double>(cold->people) / cold->latency.count, cold->faces_learned,
              cold->latency.count);
  std::printf("warm Analyze: carried results per person: fast %.2f, full %.2f\n",
              static_cast<double>(warm_fast->carried) / std::max(1, warm_fast->people),
              static_cast<double>(warm_full->carried) / std::max(1, warm_full->people));
  PrintStages("warm Analyze (fast)", *warm_fast);
  PrintStages("warm Analyze (full recompute)", *warm_full);
  PrintStages("vtest stream (fast)", stream_fast);
  PrintStages("vtest stream (full recompute)", stream_full);
  PrintStages("face-api sample2 pan (fast)", faces_fast);
  PrintStages("face-api sample2 pan (full recompute)", faces_full);
  const double one_fast = FramesPerSecond(stream_fast);
  const double one_full = FramesPerSecond(stream_full);
  std::printf("stream of %zu frames, end to end [fps]: fast %.1f, full %.1f (ratio %.2f)\n",
              video.size(), one_fast, one_full, one_fast / one_full);
  std::printf("vtest people per frame %.1f, carried results per person (fast) %.2f\n",
              static_cast<double>(stream_fast.people) / stream_fast.latency_ms.size(),
              static_cast<double>(stream_fast.carried) / std::max(1, stream_fast.people));
  const double faces_fps_fast = FramesPerSecond(faces_fast);
  const double faces_fps_full = FramesPerSecond(faces_full);
  std::printf(
      "face-bearing stream (sample2 pan) of %zu frames, end to end [fps]: fast %.1f, full %.1f "
      "(ratio %.2f); people per frame %.1f, carried results per person (fast) %.2f\n",
      faces_video.size(), faces_fps_fast, faces_fps_full, faces_fps_fast / faces_fps_full,
      static_cast<double>(faces_fast.people) / faces_fast.latency_ms.size(),
      static_cast<double>(faces_fast.carried) / std::max(1, faces_fast.people));
  for (const int count : {2, 4}) {
    const double fast = concurrent[{count, false}];
    const double full = concurrent[{count, true}];
    std::printf(
        "%d concurrent streams, total [fps]: fast %.1f (x%.2f of one), full %.1f (x%.2f of one)\n",
        count, fast, fast / one_fast, full, full / one_full);
  }
  std::printf("server resident memory [MB]: idle after start %.0f, now %.0f, peak %.0f\n", idle_mb,
              server->ResidentMb("VmRSS"), server->ResidentMb("VmHWM"));
  std::printf("ratio Analyze cold / 90 ms target (median): %.2f\n", cold->latency.median / 90.0);
  std::printf("ratio Analyze warm (fast) / 33 ms target (median): %.2f\n",
              Summarise(warm_fast->latency_ms).median / 33.0);
  std::printf("ratio stream fps (fast) / 30 fps target: %.2f\n", one_fast / 30.0);
  std::printf("ratio stream fps fast / full (target >= 1): %.2f\n", one_fast / one_full);
  std::printf("ratio face-bearing stream fps (fast) / 30 fps target: %.2f\n",
              faces_fps_fast / 30.0);
  std::printf("ratio peak memory / 600 MB target: %.2f\n", server->ResidentMb("VmHWM") / 600.0);
  std::printf("ratio start-up / 3 s target (median): %.2f\n", Summarise(startups).median / 3000.0);
  server.reset();  // the rows below want the machine to themselves
  if (!PrintWatchedStreamRows(binary, options.server_config, scratch / "watched", video)) return 1;
  if (!CompareThreading(options, binary, scratch, video)) return 1;
  if (options.first_frames && !PrintFirstFrameRows(binary, options.server_config, photos.front())) {
    std::fprintf(stderr, "pmf-bench: a first-frame scenario failed\n");
    return 1;
  }
  return 0;
}

}  // namespace pmf::bench
