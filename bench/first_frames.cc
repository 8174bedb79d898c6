#include "first_frames.h"

#include <cstdio>
#include <optional>
#include <thread>
#include <vector>

#include "bench_stats.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "server_process.h"

namespace pmf::bench {
namespace {

// Fresh servers whose first Analyze is measured.
constexpr int kStarts = 3;
// Warm calls after each first one; their median is the reference.
constexpr int kWarmCalls = 5;
// [s] idle periods before a call: a behaviour that looked away for a moment,
// one that paused for half a minute, and one past a minute (the idle page
// reclaim some kernels run, e.g. DAMON's at 60 s, would have struck).
const int kIdleSeconds[] = {5, 30, 70};

struct Call {
  double latency_ms = 0;
  double pose_ms = 0;
};

std::optional<Call> Analyze(pmf::v1::PeopleManagement::Stub& stub, const std::string& jpeg) {
  pmf::v1::AnalyzeResponse response;
  const std::optional<double> latency_ms = TimedAnalyze(stub, jpeg, &response);
  if (!latency_ms) return std::nullopt;
  Call call{*latency_ms, 0};
  for (const auto& timing : response.timings()) {
    if (timing.stage() == "pose") call.pose_ms = timing.milliseconds();
  }
  return call;
}

struct Rows {
  std::vector<double> latency, pose;
  void Add(const Call& call) {
    latency.push_back(call.latency_ms);
    pose.push_back(call.pose_ms);
  }
};

void PrintRows(const std::string& name, const Rows& rows, const Rows& warm) {
  const Summary latency = Summarise(rows.latency), pose = Summarise(rows.pose);
  std::printf("%s\n", FormatRow(name + ", Analyze", latency).c_str());
  std::printf("%s\n", FormatRow(name + ", its pose stage", pose).c_str());
  std::printf("ratio %s / warm (median): Analyze %.2f, pose %.2f\n", name.c_str(),
              latency.median / Summarise(warm.latency).median,
              pose.median / Summarise(warm.pose).median);
}

// The first call after each of kIdleSeconds on `server`, and warm calls
// right after each.
bool IdleRows(const ServerProcess& server, const std::string& jpeg, const std::string& label) {
  auto stub = pmf::v1::PeopleManagement::NewStub(server.NewChannel());
  Rows warm;
  for (int i = 0; i < kWarmCalls; ++i) {
    const auto call = Analyze(*stub, jpeg);
    if (!call) return false;
    warm.Add(*call);
  }
  for (const int seconds : kIdleSeconds) {
    std::this_thread::sleep_for(std::chrono::seconds(seconds));
    const auto first = Analyze(*stub, jpeg);
    if (!first) return false;
    Rows idle;
    idle.Add(*first);
    PrintRows("first after " + std::to_string(seconds) + " s idle (" + label + ")", idle, warm);
  }
  return true;
}

}  // namespace

bool PrintFirstFrameRows(const std::string& server_binary, const std::string& server_config,
                         const std::string& jpeg) {
  const fs::path scratch = fs::temp_directory_path() / "pmf-bench-first-frames";
  Rows first, warm;
  for (int i = 0; i < kStarts; ++i) {
    const auto server =
        ServerProcess::Start(server_binary, server_config, scratch / ("start" + std::to_string(i)));
    if (server == nullptr) return false;
    auto stub = pmf::v1::PeopleManagement::NewStub(server->NewChannel());
    const auto call = Analyze(*stub, jpeg);
    if (!call) return false;
    first.Add(*call);
    for (int k = 0; k < kWarmCalls; ++k) {
      const auto again = Analyze(*stub, jpeg);
      if (!again) return false;
      warm.Add(*again);
    }
  }
  std::printf("first frames: one 640x480 photo, %d fresh servers, %d warm calls after each\n",
              kStarts, kWarmCalls);
  std::printf("%s\n", FormatHeader().c_str());
  std::printf("%s\n", FormatRow("warm, Analyze", Summarise(warm.latency)).c_str());
  std::printf("%s\n", FormatRow("warm, its pose stage", Summarise(warm.pose)).c_str());
  PrintRows("first after start-up", first, warm);

  const auto server = ServerProcess::Start(server_binary, server_config, scratch / "idle");
  if (server == nullptr || !IdleRows(*server, jpeg, "keep-warm as configured")) return false;
  if (!server_config.empty()) return true;
  const fs::path on = scratch / "keep-warm-on.json";
  std::ofstream(on) << R"({"pose": {"keep_warm_idle_ms": 5000}})";
  const auto kept_warm = ServerProcess::Start(server_binary, on.string(), scratch / "idle-on");
  return kept_warm != nullptr && IdleRows(*kept_warm, jpeg, "keep-warm every 5 s");
}

}  // namespace pmf::bench
