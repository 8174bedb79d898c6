#include "stream_client.h"

#include <algorithm>
#include <cstdio>
#include <thread>

#include <grpcpp/grpcpp.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bench_stats.h"
#include "frames.h"
#include "pmf/core/paths.h"

namespace pmf::bench {

std::vector<std::string> VideoJpegs(int count) {
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  std::vector<std::string> jpegs;
  cv::Mat frame, small;
  while (static_cast<int>(jpegs.size()) < count && video.read(frame)) {
    cv::resize(frame, small, {640, 480}, 0, 0, cv::INTER_AREA);
    jpegs.push_back(Jpeg(small));
  }
  return jpegs;
}

std::vector<std::string> PanAcrossSofaJpegs(int count) {
  const cv::Mat photo = cv::imread((core::DataDir() / "face-api/sample2.jpg").string());
  if (photo.empty()) return {};
  // 4 px a frame: at 30 fps a slow head turn of the robot (~3 degrees/s).
  constexpr int kStepPx = 4;
  cv::Mat scaled;
  cv::resize(photo, scaled, {1000, photo.rows * 1000 / photo.cols}, 0, 0, cv::INTER_AREA);
  const int travel = std::max(1, scaled.cols - 640);
  const int height = std::min(480, scaled.rows);
  const int y = std::max(0, (scaled.rows - 480) / 2);
  std::vector<std::string> jpegs;
  for (int i = 0; i < count; ++i) {
    const int along = (kStepPx * i) % (2 * travel);  // there and back again
    const int x = along <= travel ? along : 2 * travel - along;
    cv::Mat window(480, 640, CV_8UC3, cv::Scalar::all(0));
    scaled(cv::Rect(x, y, 640, height)).copyTo(window(cv::Rect(0, 0, 640, height)));
    jpegs.push_back(Jpeg(window));
  }
  return jpegs;
}

StreamRun RunStream(pmf::v1::PeopleManagement::Stub& stub, const std::vector<std::string>& jpegs,
                    const std::string& stream_id, bool recompute_all, int skip_frames) {
  StreamRun run;
  grpc::ClientContext context;
  auto stream = stub.StreamAnalyze(&context);
  const auto start = Clock::now();
  for (std::size_t i = 0; i < jpegs.size(); ++i) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(jpegs[i]);
    request.set_stream_id(stream_id);
    request.set_recompute_all(recompute_all);
    pmf::v1::AnalyzeResponse response;
    const auto sent = Clock::now();
    if (!stream->Write(request) || !stream->Read(&response)) break;
    if (static_cast<int>(i) < skip_frames) continue;
    run.latency_ms.push_back(MillisecondsSince(sent));
    double stages_ms = 0;
    for (const auto& timing : response.timings()) {
      run.stage_ms[timing.stage()].push_back(timing.milliseconds());
      if (timing.stage() != "server_total") stages_ms += timing.milliseconds();
    }
    // What the stages do not cover: request checks, proto conversion, locks.
    run.stage_ms["server_total - stages"].push_back(
        run.stage_ms["server_total"].empty() ? 0 : run.stage_ms["server_total"].back() - stages_ms);
    run.people += response.people_size();
    for (const auto& person : response.people()) run.carried += person.carried_size();
  }
  run.wall_ms = MillisecondsSince(start);
  stream->WritesDone();
  const grpc::Status status = stream->Finish();
  run.ok = status.ok() && run.latency_ms.size() == jpegs.size() - skip_frames;
  if (!status.ok()) std::fprintf(stderr, "pmf-bench: stream: %s\n", status.error_message().c_str());
  return run;
}

double FramesPerSecond(const StreamRun& run) {
  return run.wall_ms > 0 ? 1000.0 * run.latency_ms.size() / run.wall_ms : 0;
}

std::optional<double> ConcurrentFps(const ServerProcess& server,
                                    const std::vector<std::string>& jpegs, int count,
                                    bool recompute_all, const std::string& stream_prefix) {
  std::vector<StreamRun> runs(static_cast<std::size_t>(count));
  std::vector<std::thread> clients;
  const auto start = Clock::now();
  for (int c = 0; c < count; ++c) {
    clients.emplace_back([&, c] {
      auto stub = pmf::v1::PeopleManagement::NewStub(server.NewChannel());
      runs[static_cast<std::size_t>(c)] =
          RunStream(*stub, jpegs,
                    stream_prefix + "-x" + std::to_string(count) + "-" + std::to_string(c) +
                        (recompute_all ? "-full" : "-fast"),
                    recompute_all);
    });
  }
  for (std::thread& client : clients) client.join();
  const double wall_ms = MillisecondsSince(start);
  std::size_t frames = 0;
  for (const StreamRun& run : runs) {
    if (!run.ok) return std::nullopt;
    frames += run.latency_ms.size();
  }
  return 1000.0 * static_cast<double>(frames) / wall_ms;
}

}  // namespace pmf::bench
