// Load: the real pmf-server binary (a child process, so a crash shows as its
// exit) under 8 concurrent clients sending a mix of valid calls, hostile
// requests (about one in four) and streams abandoned after a few frames, on
// both services: Analyze and StreamAnalyze, and PersonFollowing's Identify,
// Follow and CreateTargetModel (following_calls.h) against a model made at
// the start. Every valid call must be answered OK, every hostile one with
// its proper status, the server must live through it, and its resident
// memory must stay flat from one round to the next (a leak grows it every
// round).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "following_calls.h"
#include "pmf/core/paths.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

constexpr int kClients = 8;
constexpr int kRounds = 2;

// Calls per client and round: 250, or $PMF_LOAD_CALLS_PER_CLIENT (scripts/test
// --sanitize thread with PMF_TSAN_TESTS=LoadTest: TSan makes each call ~10x
// slower).
int CallsPerClient() {
  const char* text = std::getenv("PMF_LOAD_CALLS_PER_CLIENT");
  const int calls = text == nullptr ? 0 : std::atoi(text);
  return calls > 0 ? calls : 250;
}

// A sanitizer build's server keeps freed memory in quarantine (ASan) or
// shadow memory (TSan), so its resident size says nothing about leaks there;
// LeakSanitizer checks those at exit instead.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizedBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitizedBuild = true;
#else
constexpr bool kSanitizedBuild = false;
#endif
#else
constexpr bool kSanitizedBuild = false;
#endif
// [MB] a round may add this much resident memory after the first (allocator
// caches settle in the first round; a leak of a decoded 320x240 frame per
// call would add ~230 MB a round). 40 MB before PersonFollowing joined the
// mix. With it, while CreateTargetModel still held whole decoded turns, the
// second round grew +72 and +81 MB (the allocator keeping what concurrent
// turns left); since the turn builder keeps features and trims after each
// frame, the fresh-clone CI run measured 446 -> 477 MB (+31 MB): 60 leaves
// room for the shared machine's noise, and a turn kept per create (~6.5 MB
// x ~50 creates a round) or a frame per call would still exceed it.
constexpr double kFlatMb = 60.0;

double ResidentMb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  }
  return 0;
}

// face-api sample1 (three women at a bar) at 320x240: a real frame, cheap.
std::string SmallPhoto() {
  const cv::Mat photo = cv::imread((core::DataDir() / "face-api/sample1.jpg").string());
  if (photo.empty()) return {};
  cv::Mat small;
  cv::resize(photo, small, {320, 240}, 0, 0, cv::INTER_AREA);
  return JpegOf(small, 95);  // OpenCV's default quality
}

struct Tally {
  std::mutex mutex;
  std::map<std::string, int> by_kind_and_code;  // "kind CODE" -> calls
  std::vector<std::string> unexpected;
  int calls = 0;
  void Add(const std::string& kind, const grpc::Status& status, grpc::StatusCode expected) {
    Add(kind, status, std::set<grpc::StatusCode>{expected});
  }
  void Add(const std::string& kind, const grpc::Status& status,
           const std::set<grpc::StatusCode>& expected) {
    const std::lock_guard<std::mutex> lock(mutex);
    ++calls;
    ++by_kind_and_code[kind + " " + std::to_string(status.error_code())];
    if (!expected.contains(status.error_code()) && unexpected.size() < 20) {
      std::string wanted;
      for (const grpc::StatusCode code : expected) {
        wanted += (wanted.empty() ? "" : " or ") + std::to_string(code);
      }
      unexpected.push_back(kind + ": got " + std::to_string(status.error_code()) + " \"" +
                           status.error_message() + "\", wanted " + wanted);
    }
  }
  void Add(const FollowingOutcome& outcome) { Add(outcome.kind, outcome.status, outcome.expected); }
};

void SetDeadline(grpc::ClientContext& context) {
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
}

// Share of the PersonFollowing calls [% of a client's calls] (PeopleManagement's
// get the rest): Identify, Follow, then CreateTargetModel, valid and hostile.
// CreateTargetModel is the dearest (12 frames and a model build), hence rare.
struct FollowingShare {
  int percent;
  FollowingKind kind;
};
constexpr FollowingShare kFollowingMix[] = {
    {8, FollowingKind::kIdentify},
    {3, FollowingKind::kIdentifyTinyDeadline},
    {2, FollowingKind::kIdentifyTooManyCandidates},
    {2, FollowingKind::kIdentifyUnknownModel},
    {2, FollowingKind::kIdentifyBadDepthSize},
    {5, FollowingKind::kFollow},
    {3, FollowingKind::kFollowAbandoned},
    {1, FollowingKind::kFollowUnknownModel},
    {1, FollowingKind::kCreateAndDelete},
    {2, FollowingKind::kCreateBadDepthSize},
    {1, FollowingKind::kCreateAbandoned},
};

// The following call `dice` in [0, 30) picks.
FollowingKind FollowingKindOf(int dice) {
  for (const FollowingShare& share : kFollowingMix) {
    if (dice < share.percent) return share.kind;
    dice -= share.percent;
  }
  return FollowingKind::kIdentify;
}

// One client's calls: what each is decided by a seeded generator.
void RunClient(const std::shared_ptr<grpc::Channel>& channel, const std::string& photo,
               const FollowingInputs& following, int client, int round, Tally& tally) {
  const auto stub = pmf::v1::PeopleManagement::NewStub(channel);
  const auto following_stub = pmf::v1::PersonFollowing::NewStub(channel);
  const std::vector<HostileCase> hostile = HostileCases();
  std::mt19937 rng(static_cast<unsigned>(1000 * round + client));
  const std::string stream_id = "load-" + std::to_string(client);
  std::int64_t stream_ms = 1'700'000'000'000 + 1'000'000LL * round;
  const int calls = CallsPerClient();
  for (int call = 0; call < calls; ++call) {
    const int dice = static_cast<int>(rng() % 100);
    grpc::ClientContext context;
    SetDeadline(context);
    if (dice >= 70) {  // PersonFollowing: 30 %
      tally.Add(FollowingCall(*following_stub, following, FollowingKindOf(dice - 70),
                              round * calls + call));
      continue;
    }
    if (dice < 28) {  // a one-off photo
      pmf::v1::AnalyzeRequest request;
      request.set_image(photo);
      pmf::v1::AnalyzeResponse response;
      tally.Add("Analyze", stub->Analyze(&context, request, &response), grpc::StatusCode::OK);
    } else if (dice < 40) {  // the client's own tracked stream
      pmf::v1::AnalyzeRequest request;
      request.set_image(photo);
      request.set_stream_id(stream_id);
      stream_ms += 100;
      *request.mutable_timestamp() =
          google::protobuf::util::TimeUtil::MillisecondsToTimestamp(stream_ms);
      pmf::v1::AnalyzeResponse response;
      tally.Add("Analyze(stream)", stub->Analyze(&context, request, &response),
                grpc::StatusCode::OK);
    } else if (dice < 50) {  // cheap queries
      pmf::v1::ListFacesResponse faces;
      tally.Add("ListFaces", stub->ListFaces(&context, {}, &faces), grpc::StatusCode::OK);
    } else if (dice < 60) {  // a stream abandoned after three frames
      auto stream = stub->StreamAnalyze(&context);
      int answered = 0;
      for (int frame = 0; frame < 3; ++frame) {
        pmf::v1::AnalyzeRequest request;
        request.set_image(photo);
        pmf::v1::AnalyzeResponse response;
        if (!stream->Write(request) || !stream->Read(&response)) break;
        ++answered;
      }
      if (answered < 3) {  // the server ended the call: say why
        tally.Add("StreamAnalyze(ended early)", stream->Finish(), grpc::StatusCode::OK);
        continue;
      }
      context.TryCancel();  // gone without WritesDone, as a robot that lost its network
      tally.Add("StreamAnalyze(abandoned after 3 frames)", stream->Finish(),
                grpc::StatusCode::CANCELLED);
    } else {  // hostile
      const HostileCase& c = hostile[rng() % hostile.size()];
      pmf::v1::AnalyzeResponse response;
      tally.Add("Analyze(" + c.name + ")", stub->Analyze(&context, c.request, &response),
                c.expected);
    }
  }
}

TEST(LoadTest, EightClientsMixedAndHostileCallsAndAbandonedStreams) {
  const std::string photo = SmallPhoto();
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  // The hostile "message over max_message_bytes" case is sized for the test
  // limit. A sanitizer build's server runs ~10x slower: on a shared 2-core
  // machine 8 clients then wait past the default 2 s queue limit, and the
  // busy answer (RESOURCE_EXHAUSTED, a proper status) would hide what this
  // run checks there, that nothing crashes or leaks (both limits below the
  // clients' 60 s deadline, so a stuck call still shows as the server's answer).
  // Elsewhere the queue may be waited in for 8 s (default 2 s, still below the
  // default limits.max_request_ms of 10 s that includes the wait): a
  // CreateTargetModel holds its slot for its whole stream (~1 s here), and a
  // few at once on a 2-core machine shared with other work must not turn the
  // valid calls queued behind them into busy answers.
  std::ofstream(dir / "config.json")
      << R"({"limits": {"max_message_bytes": )" << kTestMaxMessageBytes
      << (kSanitizedBuild ? R"(, "max_queue_wait_ms": 45000, "max_request_ms": 50000)"
                          : R"(, "max_queue_wait_ms": 8000)")
      << "}}";
  const pid_t server =
      Spawn(PMF_SERVER_BINARY,
            {"--listen", "127.0.0.1:0", "--data-dir", (dir / "data").string(), "--config",
             (dir / "config.json").string(), "--port-file", (dir / "port").string()});
  const auto port = ReadPort(dir / "port", std::chrono::seconds(60));
  ASSERT_TRUE(port.has_value()) << "pmf-server did not start";
  const std::string address = "127.0.0.1:" + std::to_string(*port);

  // The target model Identify and Follow use, made through the server.
  auto following = MakeFollowingInputs(photo);
  ASSERT_TRUE(following.ok()) << following.status();
  const auto model_start = std::chrono::steady_clock::now();
  auto model_id = CreateModel(*pmf::v1::PersonFollowing::NewStub(
                                  grpc::CreateChannel(address, grpc::InsecureChannelCredentials())),
                              *following);
  ASSERT_TRUE(model_id.ok()) << model_id.status();
  following->model_id = *model_id;
  std::printf(
      "load: target model of a %zu-frame turn made in %.0f ms; resident memory %.0f MB\n",
      following->turn.size(),
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - model_start)
          .count(),
      ResidentMb(server));

  std::vector<double> resident;  // [MB] after each round
  Tally tally;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<std::thread> clients;
    for (int c = 0; c < kClients; ++c) {
      clients.emplace_back([&, c] {
        RunClient(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()), photo,
                  *following, c, round, tally);
      });
    }
    for (std::thread& client : clients) client.join();
    ASSERT_FALSE(WaitForExit(server, std::chrono::milliseconds(0)).has_value())
        << "pmf-server died in round " << round;
    resident.push_back(ResidentMb(server));
  }

  std::printf("load: %d calls from %d clients in %d rounds; resident memory after each round:",
              tally.calls, kClients, kRounds);
  for (const double mb : resident) std::printf(" %.0f MB", mb);
  std::printf("\n");
  for (const auto& [kind_and_code, calls] : tally.by_kind_and_code) {
    std::printf("  %-60s %6d\n", kind_and_code.c_str(), calls);
  }
  EXPECT_EQ(tally.calls, kClients * CallsPerClient() * kRounds);
  EXPECT_TRUE(tally.unexpected.empty())
      << tally.unexpected.size()
      << " unexpected, first: " << (tally.unexpected.empty() ? "" : tally.unexpected[0]);
  if (!kSanitizedBuild) {
    EXPECT_LT(resident.back() - resident.front(), kFlatMb) << "memory grows round by round";
  }

  // Only the start's model is left: the mix's are deleted, and an abandoned
  // turn keeps none (the last one's build may still be finishing: 30 s).
  const auto following_stub = pmf::v1::PersonFollowing::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  int models = CountModels(*following_stub);
  for (int tries = 0; models != 1 && tries < 60; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    models = CountModels(*following_stub);
  }
  EXPECT_EQ(models, 1) << "target models left behind by the mix";

  // Still serving, and a clean stop.
  grpc::ClientContext context;
  SetDeadline(context);
  pmf::v1::ListFacesResponse faces;
  EXPECT_TRUE(pmf::v1::PeopleManagement::NewStub(
                  grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))
                  ->ListFaces(&context, {}, &faces)
                  .ok());
  ::kill(server, SIGTERM);
  EXPECT_EQ(WaitForExit(server, std::chrono::seconds(30)), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing
