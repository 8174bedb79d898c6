#include "turn_memory.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_stats.h"
#include "pmf/core/paths.h"
#include "pmf/v1/following.grpc.pb.h"
#include "server/server_config.h"
#include "server_process.h"

namespace pmf::bench {
namespace {

// How often the server's VmRSS is read while the turns are sent.
constexpr auto kSampleEvery = std::chrono::milliseconds(100);
// Idle readings after the calls: when the server has settled.
constexpr int kIdleAfterS[] = {2, 5};
// The frame of a robot's 1080p camera; face-api's sample1.jpg (1920x1200,
// three women at a bar) squeezed to it.
const cv::Size kFrameSize(1920, 1080);
// The middle woman (tests/server/sample1.h: 760, 250, 400 x 700 in the
// 1200-px photo) at 1 m, the turn's foreground; the bar behind at 3 m.
const cv::Rect kPersonBox(760, 225, 400, 630);

// One TargetFrame as a robot would send it: JPEG colour and FLOAT32 depth.
bool MakeFrame(pmf::v1::TargetFrame* frame) {
  const cv::Mat photo =
      cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
  if (photo.empty()) return false;
  cv::Mat bgr;
  cv::resize(photo, bgr, kFrameSize, 0, 0, cv::INTER_AREA);
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  frame->mutable_image()->set_encoded(std::string(jpeg.begin(), jpeg.end()));
  cv::Mat depth(kFrameSize, CV_32F, cv::Scalar(3.0f));
  depth(kPersonBox).setTo(1.0f);
  pmf::v1::DepthImage* out = frame->mutable_depth()->mutable_depth();
  out->set_width(depth.cols);
  out->set_height(depth.rows);
  out->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  out->set_data(reinterpret_cast<const char*>(depth.data), depth.total() * sizeof(float));
  return true;
}

struct CallResult {
  grpc::Status status;
  pmf::v1::TargetModel model;
  double seconds = 0;
};

CallResult SendTurn(const std::shared_ptr<grpc::Channel>& channel, pmf::v1::TargetFrame frame,
                    int frames, const std::string& name) {
  CallResult result;
  const auto start = Clock::now();
  auto stub = pmf::v1::PersonFollowing::NewStub(channel);
  grpc::ClientContext context;
  auto writer = stub->CreateTargetModel(&context, &result.model);
  for (int i = 0; i < frames; ++i) {
    frame.set_model_name(i == 0 ? name : "");
    if (!writer->Write(frame)) break;
  }
  writer->WritesDone();
  result.status = writer->Finish();
  result.seconds = MillisecondsSince(start) / 1000.0;
  return result;
}

// VmRSS every kSampleEvery until stopped.
class RssSampler {
 public:
  explicit RssSampler(const ServerProcess& server) : server_(server), thread_([this] { Run(); }) {}
  ~RssSampler() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::vector<double> samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  void Run() {
    while (!stop_) {
      const double mb = server_.ResidentMb("VmRSS");
      {
        std::lock_guard lock(mutex_);
        samples_.push_back(mb);
      }
      std::this_thread::sleep_for(kSampleEvery);
    }
  }
  const ServerProcess& server_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<double> samples_;
  std::thread thread_;
};

std::string ServerBinary(const TurnMemoryOptions& options) {
  if (!options.server_binary.empty()) return options.server_binary;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "pmf-server").string();
}

// The config the server runs with (its defaults without --server-config).
server::ServerConfig ServerConfigOf(const TurnMemoryOptions& options) {
  if (options.server_config.empty()) return {};
  auto config = server::LoadServerConfig(options.server_config);
  return config.ok() ? *config : server::ServerConfig{};
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int RunTurnMemoryScenario(const TurnMemoryOptions& options) {
  pmf::v1::TargetFrame frame;
  if (!MakeFrame(&frame)) {
    std::fprintf(stderr, "pmf-bench: face-api/sample1.jpg is missing; run scripts/setup\n");
    return 2;
  }
  const server::ServerConfig config = ServerConfigOf(options);
  const int budget_mb = config.following.max_turn_memory_mb;
  const std::int64_t message_mb = config.max_message_bytes >> 20;
  const std::string binary = ServerBinary(options);
  auto server = ServerProcess::Start(binary, options.server_config,
                                     fs::temp_directory_path() / "pmf-bench-turn-memory");
  if (server == nullptr) {
    std::fprintf(stderr, "pmf-bench: %s did not reach SERVING\n", binary.c_str());
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // settled after start-up
  const double startup_mb = server->ResidentMb("VmRSS");
  std::printf(
      "turn memory: %d concurrent CreateTargetModel x %d frames %dx%d (JPEG %.0f KB + "
      "FLOAT32 depth %.1f MB a frame)\n",
      options.calls, options.frames, kFrameSize.width, kFrameSize.height,
      frame.image().encoded().size() / 1024.0, frame.depth().depth().data().size() / 1048576.0);
  std::printf("  start-up resident (VmRSS)       %8.0f MB\n", startup_mb);

  std::vector<CallResult> results(options.calls);
  const auto start = Clock::now();
  {
    RssSampler sampler(*server);
    std::vector<std::thread> calls;
    for (int c = 0; c < options.calls; ++c) {
      calls.emplace_back([&, c] {
        results[c] = SendTurn(server->NewChannel(), frame, options.frames,
                              "bench turn " + std::to_string(c));
      });
    }
    for (std::thread& call : calls) call.join();
    sampler.Stop();
    const std::vector<double> samples = sampler.samples();
    const double peak = samples.empty() ? 0 : *std::max_element(samples.begin(), samples.end());
    const double bound = startup_mb + budget_mb;
    std::printf("  calls took                      %8.1f s (%zu samples every %lld ms)\n",
                MillisecondsSince(start) / 1000.0, samples.size(),
                static_cast<long long>(kSampleEvery.count()));
    for (int c = 0; c < options.calls; ++c) {
      std::printf("  call %d: %-24s %6.1f s, %d frames -> %d model images\n", c,
                  results[c].status.ok()
                      ? "OK"
                      : ("code " + std::to_string(results[c].status.error_code())).c_str(),
                  results[c].seconds, results[c].model.num_frames_received(),
                  results[c].model.num_model_images());
      if (!results[c].status.ok()) {
        std::printf("          %s\n", results[c].status.error_message().c_str());
      }
    }
    std::printf("  resident during calls, median   %8.0f MB\n", Median(samples));
    std::printf("  resident during calls, peak     %8.0f MB (sampled VmRSS)\n", peak);
    std::printf("  peak resident (VmHWM)           %8.0f MB\n", server->ResidentMb("VmHWM"));
    // docs/following.md "Memory": the budget does not cover gRPC's buffers
    // of the incoming stream, allowed 2 x limits.max_message_bytes a call.
    const double stated = bound + options.calls * 2.0 * static_cast<double>(message_mb);
    const double hwm = server->ResidentMb("VmHWM");
    std::printf(
        "  budget bound                    %8.0f MB (start-up %.0f + "
        "following.max_turn_memory_mb %d)\n",
        bound, startup_mb, budget_mb);
    std::printf(
        "  stated bound                    %8.0f MB (+ gRPC's buffers: 2 x "
        "limits.max_message_bytes %lld MB per call)\n",
        stated, static_cast<long long>(message_mb));
    std::printf("  ratio peak VmHWM / budget bound %8.2f\n", hwm / bound);
    std::printf("  ratio peak VmHWM / stated bound %8.2f\n", hwm / stated);
  }
  int waited_s = 0;
  for (int after_s : kIdleAfterS) {
    std::this_thread::sleep_for(std::chrono::seconds(after_s - waited_s));
    waited_s = after_s;
    const double idle = server->ResidentMb("VmRSS");
    std::printf(
        "  idle resident %d s after         %8.0f MB (%+.0f MB vs start-up; target "
        "within 100)\n",
        after_s, idle, idle - startup_mb);
  }
  return 0;
}

}  // namespace pmf::bench
