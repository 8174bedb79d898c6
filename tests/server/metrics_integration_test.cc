// /metrics of the real server (real pose and face models, real photo and
// video), scraped over HTTP before and after a known set of real calls: each
// counter moves by exactly the calls made. Also: no endpoint unless
// configured, and a metrics port in use stops the start.
// Photo: face-api's sample1.jpg (three women at a bar, sample1.h); video:
// opencv's vtest.avi (pedestrians).
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "tests/server/sample1.h"
#include "tests/server/test_server.h"

// After every header that reaches Eigen: httplib.h brings <resolv.h>, whose
// `_res` macro breaks Eigen's parameters of that name.
#include <httplib.h>

namespace pmf::server::testing {
namespace {

using Scrape = std::map<std::string, double>;  // series (name{labels}) -> value

// One GET /metrics, parsed: every sample line's series and value.
Scrape ScrapeMetrics(int port) {
  httplib::Client client("127.0.0.1", port);
  const auto response = client.Get("/metrics");
  EXPECT_TRUE(response) << "no answer from the metrics port " << port;
  if (!response) return {};
  EXPECT_EQ(response->status, 200);
  Scrape samples;
  std::istringstream lines(response->body);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.starts_with('#')) continue;
    const std::size_t space = line.rfind(' ');
    samples[line.substr(0, space)] = std::stod(line.substr(space + 1));
  }
  return samples;
}

double Get(const Scrape& scrape, const std::string& series) {
  const auto found = scrape.find(series);
  return found == scrape.end() ? 0.0 : found->second;
}

std::string Calls(const std::string& method, const std::string& code) {
  return "pmf_rpc_calls_total{service=\"pmf.v1.PeopleManagement\",method=\"" + method +
         "\",code=\"" + code + "\"}";
}

std::string StageCount(const std::string& stage) {
  return "pmf_stage_duration_seconds_count{stage=\"" + stage + "\"}";
}

// The TCP ports this process listens on: its socket fds matched against the
// kernel's table of listening sockets.
std::set<int> ListeningPortsOfThisProcess() {
  std::set<std::string> inodes;
  for (const auto& fd : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code error;
    const std::string target = std::filesystem::read_symlink(fd.path(), error).string();
    if (!error && target.starts_with("socket:["))
      inodes.insert(target.substr(8, target.size() - 9));
  }
  std::set<int> ports;
  for (const char* table : {"/proc/self/net/tcp", "/proc/self/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
          timeout >> inode;
      if (state != "0A" || !inodes.contains(inode)) continue;  // 0A: TCP_LISTEN
      ports.insert(std::stoi(local.substr(local.find(':') + 1), nullptr, 16));
    }
  }
  return ports;
}

ServerConfig WithMetrics(ServerConfig config) {
  config.metrics.listen = "127.0.0.1:0";
  return config;
}

pmf::v1::AnalyzeRequest PhotoRequest(const cv::Mat& photo, const std::string& stream_id = "") {
  pmf::v1::AnalyzeRequest request;
  request.set_image(JpegOf(photo, 92));
  request.set_stream_id(stream_id);
  return request;
}

class MetricsServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = Sample1();
    ASSERT_FALSE(photo_.empty()) << "run scripts/setup (face-api sample1.jpg)";
    auto started = StartRealModelServer({}, WithMetrics(RealPhotoConfig()));
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
    ASSERT_GT(running_.server->metrics_port(), 0);
  }

  Scrape ScrapeNow() const { return ScrapeMetrics(running_.server->metrics_port()); }

  // `frames` frames of vtest.avi through one StreamAnalyze call.
  void StreamVideo(int frames) {
    cv::VideoCapture video((core::DataDir() / "opencv" / "vtest.avi").string());
    ASSERT_TRUE(video.isOpened()) << "run scripts/setup (opencv vtest.avi)";
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    auto stream = running_.People()->StreamAnalyze(&context);
    cv::Mat frame;
    for (int i = 0; i < frames; ++i) {
      ASSERT_TRUE(video.read(frame));
      ASSERT_TRUE(stream->Write(PhotoRequest(frame)));
      pmf::v1::AnalyzeResponse response;
      ASSERT_TRUE(stream->Read(&response));
      EXPECT_GT(response.people_size(), 0) << "vtest frame " << i << " has walkers";
    }
    ASSERT_TRUE(stream->WritesDone());
    const grpc::Status status = stream->Finish();
    ASSERT_TRUE(status.ok()) << status.error_message();
  }

  cv::Mat photo_;
  InProcessServer running_;
};

TEST_F(MetricsServerTest, CountersMoveByExactlyTheCallsMade) {
  const Scrape before = ScrapeNow();

  // 3 one-off Analyze calls and 2 on a named stream, all of sample1.
  constexpr int kPhotoCalls = 3;
  constexpr int kStreamCalls = 2;
  std::string pose_version;  // as the responses name it
  for (int i = 0; i < kPhotoCalls + kStreamCalls; ++i) {
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status =
        Analyze(running_, PhotoRequest(photo_, i < kPhotoCalls ? "" : "metrics-cam"), &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(response.people_size(), 3) << "sample1: three women";
    for (const pmf::v1::ModelVersion& model : response.model_versions()) {
      if (model.name() == "pose") pose_version = model.version();
    }
  }
  ASSERT_FALSE(pose_version.empty());
  // One bad call: tracking asked without a stream to track on.
  {
    pmf::v1::AnalyzeRequest bad = PhotoRequest(photo_);
    bad.add_features(pmf::v1::FEATURE_TRACKING);
    pmf::v1::AnalyzeResponse response;
    EXPECT_EQ(Analyze(running_, bad, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  constexpr int kVideoFrames = 3;
  StreamVideo(kVideoFrames);
  const Scrape analysed = ScrapeNow();

  EXPECT_EQ(Get(analysed, Calls("Analyze", "OK")) - Get(before, Calls("Analyze", "OK")),
            kPhotoCalls + kStreamCalls);
  EXPECT_EQ(Get(analysed, Calls("Analyze", "INVALID_ARGUMENT")) -
                Get(before, Calls("Analyze", "INVALID_ARGUMENT")),
            1);
  EXPECT_EQ(Get(analysed, Calls("StreamAnalyze", "OK")) - Get(before, Calls("StreamAnalyze", "OK")),
            1);
  const std::string analyze_count =
      "pmf_rpc_duration_seconds_count{service=\"pmf.v1.PeopleManagement\",method=\"Analyze\"}";
  EXPECT_EQ(Get(analysed, analyze_count) - Get(before, analyze_count),
            kPhotoCalls + kStreamCalls + 1)
      << "the refused call is timed too";
  // Every analysed frame (photos and video) went through these stages; the
  // bad call never reached them.
  constexpr int kFrames = kPhotoCalls + kStreamCalls + kVideoFrames;
  for (const char* stage : {"decode", "pose", "server_total"}) {
    EXPECT_EQ(Get(analysed, StageCount(stage)) - Get(before, StageCount(stage)), kFrames) << stage;
  }
  // Tracking: the named stream's calls and the video's frames.
  EXPECT_EQ(Get(analysed, StageCount("tracking")) - Get(before, StageCount("tracking")),
            kStreamCalls + kVideoFrames);
  EXPECT_EQ(Get(analysed, StageCount("queue")), 0.0) << "waits have their own histogram";
  const std::string waits = "pmf_analysis_queue_wait_seconds_count";
  EXPECT_EQ(Get(analysed, waits) - Get(before, waits), kFrames) << "one slot per analysed frame";

  // The named stream stays with its people as tracks; StreamAnalyze's own
  // stream ended with its call.
  EXPECT_EQ(Get(analysed, "pmf_streams") - Get(before, "pmf_streams"), 1);
  EXPECT_GE(Get(analysed, "pmf_tracks"), 3) << "the three women of metrics-cam";
  EXPECT_EQ(Get(analysed, "pmf_analyses_in_flight"), 0);
  EXPECT_EQ(Get(analysed, "pmf_analysis_queue_depth"), 0);
  EXPECT_GT(Get(analysed, "pmf_model_load_seconds{model=\"pose\"}"), 0);
  EXPECT_EQ(Get(analysed, "pmf_model_info{model=\"pose\",version=\"" + pose_version + "\"}"), 1)
      << "the version the responses name";

  // The face stage auto-learned the strangers it met; the gauge agrees.
  const std::string auto_learned = "pmf_faces_learned_total{source=\"auto\"}";
  const double strangers = Get(analysed, auto_learned) - Get(before, auto_learned);
  EXPECT_GE(strangers, 1) << "sample1's faces are new to an empty gallery";
  EXPECT_EQ(Get(analysed, "pmf_gallery_identities") - Get(before, "pmf_gallery_identities"),
            strangers);
  EXPECT_GE(Get(analysed, "pmf_gallery_embeddings"), strangers);

  // LearnFace of the left woman, then ForgetFace of what it named.
  pmf::v1::FaceIdentity ada;
  {
    pmf::v1::LearnFaceRequest learn;
    learn.mutable_image()->set_encoded(JpegOf(LeftWomanAlone(photo_), 92));
    learn.set_name("Ada");
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    const grpc::Status status = running_.People()->LearnFace(&context, learn, &ada);
    ASSERT_TRUE(status.ok()) << status.error_message()
                             << " (the face models come with scripts/setup)";
  }
  const Scrape learned = ScrapeNow();
  const std::string by_learn_face = "pmf_faces_learned_total{source=\"learn_face\"}";
  EXPECT_EQ(Get(learned, by_learn_face) - Get(analysed, by_learn_face), 1);
  EXPECT_EQ(Get(learned, Calls("LearnFace", "OK")) - Get(analysed, Calls("LearnFace", "OK")), 1);
  EXPECT_EQ(Get(learned, waits) - Get(analysed, waits), 1) << "LearnFace takes a slot too";
  {
    pmf::v1::ForgetFaceRequest forget;
    forget.set_identity_id(ada.identity_id());
    pmf::v1::ForgetFaceResponse forgotten;
    grpc::ClientContext context;
    const grpc::Status status = running_.People()->ForgetFace(&context, forget, &forgotten);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  const Scrape after = ScrapeNow();
  const std::string by_forget_face = "pmf_faces_forgotten_total{reason=\"forget_face\"}";
  EXPECT_EQ(Get(after, by_forget_face) - Get(learned, by_forget_face), 1);
  EXPECT_EQ(Get(after, Calls("ForgetFace", "OK")) - Get(learned, Calls("ForgetFace", "OK")), 1);
  EXPECT_EQ(Get(after, "pmf_gallery_identities") - Get(learned, "pmf_gallery_identities"), -1);
  EXPECT_EQ(Get(after, "pmf_faces_forgotten_total{reason=\"evicted\"}"), 0)
      << "the gallery was far from faces.max_identities";
}

TEST(MetricsStartTest, OffByDefaultNothingElseListens) {
  auto started = StartServer(ServerConfig{});
  ASSERT_TRUE(started.ok()) << started.status();
  EXPECT_EQ(started->server->metrics_port(), 0);
  EXPECT_EQ(ListeningPortsOfThisProcess(), std::set<int>{started->server->port()})
      << "only the gRPC port";
  started->Stop();
  auto with_metrics = StartServer(WithMetrics(ServerConfig{}));
  ASSERT_TRUE(with_metrics.ok()) << with_metrics.status();
  EXPECT_EQ(ListeningPortsOfThisProcess(),
            (std::set<int>{with_metrics->server->port(), with_metrics->server->metrics_port()}));
  const int metrics_port = with_metrics->server->metrics_port();
  with_metrics->Stop();
  EXPECT_FALSE(ListeningPortsOfThisProcess().contains(metrics_port))
      << "the endpoint stops with the server";
}

TEST(MetricsStartTest, AMetricsPortInUseStopsTheStartWithAClearError) {
  // Another process' listener, as a plain socket on a free port.
  const int blocker = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(blocker, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(blocker, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  ASSERT_EQ(::listen(blocker, 1), 0);
  socklen_t length = sizeof(address);
  ASSERT_EQ(::getsockname(blocker, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const int port = ntohs(address.sin_port);

  ServerConfig config;
  config.metrics.listen = "127.0.0.1:" + std::to_string(port);
  const auto start = std::chrono::steady_clock::now();
  auto started = StartServer(config);
  const auto took = std::chrono::steady_clock::now() - start;
  ::close(blocker);
  ASSERT_FALSE(started.ok()) << "started beside another listener on " << port;
  EXPECT_EQ(started.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(started.status().message().find("already in use"), std::string::npos)
      << started.status();
  EXPECT_NE(started.status().message().find("metrics.listen"), std::string::npos)
      << started.status();
  EXPECT_LT(took, std::chrono::seconds(2)) << "said before the models load";
}

}  // namespace
}  // namespace pmf::server::testing
