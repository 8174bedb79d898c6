// ListStreams and WatchStreams through the real server: an operator's
// watcher attached while another client streams opencv's vtest.avi
// (768x576 walkers in a hall) with the real pose model gets the frames the
// stream client got, people and track ids alike, and a JPEG of the width it
// asked; the refusals (off, no token, bad arguments, too many watchers, a
// fleet's route) and a server that stops with a watcher attached.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using google::protobuf::util::MessageDifferencer;
using google::protobuf::util::TimeUtil;
using std::chrono::milliseconds;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

constexpr int kVideoFrames = 40;  // 4 s of vtest at 10 fps
constexpr char kToken[] = "watch-console-token";

// The first `count` frames of vtest.avi as JPEG files, as a robot sends them.
std::vector<std::string> VtestJpegs(int count) {
  cv::VideoCapture video((core::DataDir() / "opencv" / "vtest.avi").string());
  std::vector<std::string> jpegs;
  cv::Mat frame;
  while (static_cast<int>(jpegs.size()) < count && video.read(frame)) {
    jpegs.push_back(JpegOf(frame, /*quality=*/90));
  }
  return jpegs;
}

ServerConfig WatchingConfig(ServerConfig config) {
  config.watch.enabled = true;
  config.watch.max_watchers = 2;
  // Every 100 ms frame of the replayed 10 fps video can be watched.
  config.watch.max_fps = 30.0;
  return config;
}

// The server without a pose model: the refusals need none.
ServerConfig ModelLessConfig() {
  ServerConfig config;
  config.pipeline.pose.model_path = "/nonexistent/movenet_multipose_lightning.onnx";
  return config;
}

// A WatchStreams call on its own thread collecting every frame until cancelled.
class Watcher {
 public:
  Watcher(const InProcessServer& running, pmf::v1::WatchStreamsRequest request,
          const std::string& token = "", const std::string& route = "")
      : stub_(running.People()) {
    if (!token.empty()) context_.AddMetadata("authorization", std::string("Bearer ") + token);
    if (!route.empty()) context_.AddMetadata("pmf-stream-id", route);
    thread_ = std::thread([this, request] {
      auto reader = stub_->WatchStreams(&context_, request);
      pmf::v1::WatchedFrame frame;
      while (reader->Read(&frame)) {
        std::lock_guard lock(mutex_);
        frames_.push_back(frame);
        received_.store(static_cast<int>(frames_.size()));
      }
      status_ = reader->Finish();
      finished_.store(true);
    });
  }
  ~Watcher() { Stop(); }

  // Cancels the call (if still running) and returns how it ended.
  grpc::Status Stop() {
    if (thread_.joinable()) {
      context_.TryCancel();
      thread_.join();
    }
    return status_;
  }
  // Waits until the call ended by itself; false after `timeout`.
  bool WaitFinished(milliseconds timeout) {
    const auto give_up = Clock::now() + timeout;
    while (!finished_.load() && Clock::now() < give_up)
      std::this_thread::sleep_for(milliseconds(5));
    return finished_.load();
  }
  int received() const { return received_.load(); }
  std::vector<pmf::v1::WatchedFrame> frames() {
    std::lock_guard lock(mutex_);
    return frames_;
  }

 private:
  std::unique_ptr<pmf::v1::PeopleManagement::Stub> stub_;
  grpc::ClientContext context_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<pmf::v1::WatchedFrame> frames_;
  std::atomic<int> received_{0};
  std::atomic<bool> finished_{false};
  grpc::Status status_;
};

pmf::v1::WatchStreamsRequest WatchOf(std::vector<std::string> stream_ids, int image_width = 0) {
  pmf::v1::WatchStreamsRequest request;
  for (std::string& id : stream_ids) request.add_stream_ids(std::move(id));
  request.set_image_width(image_width);
  return request;
}

grpc::Status ListStreams(const InProcessServer& running, pmf::v1::ListStreamsResponse* response,
                         const std::string& token = "") {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  if (!token.empty()) context.AddMetadata("authorization", std::string("Bearer ") + token);
  return running.People()->ListStreams(&context, {}, response);
}

// A WatchStreams call that is expected to end at once; its status.
grpc::Status WatchStatus(const InProcessServer& running,
                         const pmf::v1::WatchStreamsRequest& request, const std::string& token = "",
                         const std::string& route = "") {
  grpc::ClientContext context;
  // A call that is let through would run until cancelled: the deadline ends it.
  context.set_deadline(std::chrono::system_clock::now() + milliseconds(500));
  if (!token.empty()) context.AddMetadata("authorization", std::string("Bearer ") + token);
  if (!route.empty()) context.AddMetadata("pmf-stream-id", route);
  auto reader = running.People()->WatchStreams(&context, request);
  pmf::v1::WatchedFrame frame;
  while (reader->Read(&frame)) {
  }
  return reader->Finish();
}

// Sends frames of `jpegs` on `stream_id` with Analyze until `done` says so
// (at most all of them); how many were sent.
template <typename Done>
int AnalyzeUntil(const InProcessServer& running, const std::vector<std::string>& jpegs,
                 const std::string& stream_id, Done done) {
  int sent = 0;
  for (const std::string& jpeg : jpegs) {
    if (done()) break;
    pmf::v1::AnalyzeRequest request;
    request.set_image(jpeg);
    request.set_stream_id(stream_id);
    pmf::v1::AnalyzeResponse response;
    EXPECT_TRUE(Analyze(running, request, &response).ok());
    ++sent;
  }
  return sent;
}

std::vector<std::string> TrackIds(const pmf::v1::AnalyzeResponse& response) {
  std::vector<std::string> ids;
  for (const pmf::v1::Person& person : response.people()) ids.push_back(person.track_id());
  return ids;
}

std::vector<std::string> EventKeys(
    const google::protobuf::RepeatedPtrField<pmf::v1::SocialEvent>& events) {
  std::vector<std::string> keys;
  for (const auto& event : events) {
    keys.push_back(event.track_id() + ":" + pmf::v1::SocialEventKind_Name(event.kind()));
  }
  return keys;
}

// Each watched frame after the first carries the events of every one of the
// stream client's frames since the previous watched one, up to its own, in
// order (the first's start when the watcher attached, unknown here).
void ExpectEveryEventOnce(const std::vector<pmf::v1::WatchedFrame>& watched,
                          const std::vector<pmf::v1::AnalyzeResponse>& answers) {
  for (std::size_t i = 1; i < watched.size(); ++i) {
    std::vector<std::string> expected;
    for (std::int64_t n = watched[i - 1].frame_number() + 1; n <= watched[i].frame_number(); ++n) {
      for (const std::string& key : EventKeys(answers[n - 1].events())) expected.push_back(key);
    }
    EXPECT_EQ(EventKeys(watched[i].events()), expected) << "frame " << watched[i].frame_number();
  }
}

class WatchServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    video_ = VtestJpegs(kVideoFrames);
    ASSERT_EQ(static_cast<int>(video_.size()), kVideoFrames) << "run scripts/setup (vtest.avi)";
    auto started = StartRealModelServer({}, WatchingConfig(RealPhotoConfig()));
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
  }

  std::vector<std::string> video_;
  InProcessServer running_;
};

// The operator sees what the robot's client got: for each watched frame the
// same people with the same track ids and boxes, every social event since
// its previous watched frame, and a JPEG of the width asked for.
TEST_F(WatchServerTest, AWatcherGetsTheStreamClientsPeopleTrackIdsAndAJpeg) {
  Watcher watcher(running_, WatchOf({"hall"}, /*image_width=*/320));
  // A second one at 2 fps without images: most frames fall to its rate
  // limit, their events must not.
  pmf::v1::WatchStreamsRequest slow_request = WatchOf({"hall"});
  slow_request.set_max_fps(2.0);
  slow_request.set_skip_images(true);
  Watcher slow(running_, slow_request);
  // Time to attach; a frame sent before it did is simply not watched, and
  // the checks below hold for whichever frames it got.
  std::this_thread::sleep_for(milliseconds(300));
  std::vector<pmf::v1::AnalyzeResponse> answers;  // by frame number - 1
  {
    grpc::ClientContext context;
    auto stream = running_.People()->StreamAnalyze(&context);
    for (int i = 0; i < kVideoFrames; ++i) {
      pmf::v1::AnalyzeRequest request;
      request.set_image(video_[static_cast<std::size_t>(i)]);
      request.set_stream_id("hall");
      *request.mutable_timestamp() = TimeUtil::MillisecondsToTimestamp(100 * i);
      ASSERT_TRUE(stream->Write(request));
      answers.emplace_back();
      ASSERT_TRUE(stream->Read(&answers.back()));
    }
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
  }
  // The last frame's watched copy may still be on its way.
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < give_up &&
         (watcher.frames().empty() || watcher.frames().back().frame_number() < kVideoFrames)) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_EQ(watcher.Stop().error_code(), grpc::StatusCode::CANCELLED);
  while (Clock::now() < give_up + std::chrono::seconds(1) &&
         (slow.frames().empty() || slow.frames().back().frame_number() < kVideoFrames)) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_EQ(slow.Stop().error_code(), grpc::StatusCode::CANCELLED);
  ExpectEveryEventOnce(slow.frames(), answers);
  const std::vector<pmf::v1::WatchedFrame> slowly = slow.frames();
  ASSERT_FALSE(slowly.empty());
  std::size_t carried_events = 0;
  for (std::size_t i = 1; i < slowly.size(); ++i) carried_events += slowly[i].events_size();
  std::printf("watched %zu of %d frames at 2 fps, with %zu events after the first\n", slowly.size(),
              kVideoFrames, carried_events);
  EXPECT_GT(carried_events, 0u) << "walkers entering the zones: the event check above is not empty";
  EXPECT_LT(slowly.size(), static_cast<std::size_t>(kVideoFrames) / 2)
      << "2 fps of a ~10+ fps stream";
  EXPECT_EQ(slowly.back().frame_number(), kVideoFrames) << "the newest frame, held until due";
  int dropped = 0;
  for (const pmf::v1::WatchedFrame& frame : slowly) {
    EXPECT_TRUE(frame.jpeg().empty()) << "skip_images";
    EXPECT_EQ(frame.jpeg_width(), 0);
    dropped += frame.dropped_frames();
  }
  // The rate limit's skips (most of the 40) are not drops. A watcher runs
  // under SCHED_IDLE (watch_rpcs.cc), so on a busy machine it may come late
  // to a due frame and the next one replaces it: that one is a drop, and
  // there are only a few.
  std::printf("2 fps watcher: %d frames dropped while due\n", dropped);
  EXPECT_LE(dropped, kVideoFrames / 4) << "rate-limited skips are not counted as drops";

  const std::vector<pmf::v1::WatchedFrame> watched = watcher.frames();
  ExpectEveryEventOnce(watched, answers);
  std::printf("watched %zu of %d frames\n", watched.size(), kVideoFrames);
  ASSERT_GE(watched.size(), 5u) << "a 30 fps watcher of a lock-step stream";
  EXPECT_EQ(watched.back().frame_number(), kVideoFrames) << "the newest frame is not lost";
  int people = 0;
  std::int64_t previous = 0;
  for (const pmf::v1::WatchedFrame& frame : watched) {
    ASSERT_EQ(frame.stream_id(), "hall");
    ASSERT_GT(frame.frame_number(), previous) << "in order";
    ASSERT_LE(frame.frame_number(), kVideoFrames);
    const pmf::v1::AnalyzeResponse& answer = answers[frame.frame_number() - 1];
    EXPECT_EQ(TrackIds(frame.analysis()), TrackIds(answer)) << "frame " << frame.frame_number();
    // The whole answer: boxes, keypoints, names, timings, this frame's events.
    EXPECT_TRUE(MessageDifferencer::Equals(frame.analysis(), answer))
        << "frame " << frame.frame_number();
    people += answer.people_size();
    // vtest is 768x576: 320 px wide keeps 4:3.
    EXPECT_EQ(frame.jpeg_width(), 320);
    EXPECT_EQ(frame.jpeg_height(), 240);
    const std::vector<unsigned char> bytes(frame.jpeg().begin(), frame.jpeg().end());
    const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
    EXPECT_EQ(image.cols, 320);
    EXPECT_EQ(image.rows, 240);
    EXPECT_EQ(frame.analysis().image_width(), 768) << "people stay in the full image's pixels";
    previous = frame.frame_number();
  }
  EXPECT_GT(people, static_cast<int>(watched.size())) << "several walkers per watched frame";

  // ListStreams: the stream with its frames and as many tracks as its tracker.
  pmf::v1::ListStreamsResponse streams;
  ASSERT_TRUE(ListStreams(running_, &streams).ok());
  ASSERT_EQ(streams.streams_size(), 1);
  EXPECT_EQ(streams.streams(0).stream_id(), "hall");
  EXPECT_EQ(streams.streams(0).frames(), kVideoFrames);
  pmf::v1::ListTrackedPeopleRequest tracked_request;
  tracked_request.set_stream_id("hall");
  pmf::v1::ListTrackedPeopleResponse tracked;
  grpc::ClientContext context;
  ASSERT_TRUE(running_.People()->ListTrackedPeople(&context, tracked_request, &tracked).ok());
  EXPECT_EQ(streams.streams(0).tracks(), tracked.people_size());
  EXPECT_GT(streams.streams(0).tracks(), 3) << "vtest's walkers";
  // (Not TimeUtil::GetCurrentTime: protobuf 3.21's has whole seconds only.)
  const std::int64_t now_ms =
      std::chrono::duration_cast<milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  const std::int64_t age_ms =
      now_ms - TimeUtil::TimestampToMilliseconds(streams.streams(0).last_frame());
  EXPECT_GE(age_ms, 0);
  EXPECT_LT(age_ms, 30000) << "the server's clock, not the frames' timestamps";
}

// StreamAnalyze without a stream_id tracks a stream of its own
// ("stream-<uuid>"): listed and watchable while the call lasts, gone after.
TEST_F(WatchServerTest, AStreamAnalyzeCallsOwnStreamIsListedAndWatched) {
  Watcher watcher(running_, WatchOf({}), /*token=*/"");
  std::this_thread::sleep_for(milliseconds(300));
  std::string own_id;
  {
    grpc::ClientContext context;
    auto stream = running_.People()->StreamAnalyze(&context);
    for (int i = 0; i < 5; ++i) {
      pmf::v1::AnalyzeRequest request;
      request.set_image(video_[static_cast<std::size_t>(i)]);
      ASSERT_TRUE(stream->Write(request));
      pmf::v1::AnalyzeResponse response;
      ASSERT_TRUE(stream->Read(&response));
      own_id = response.stream_id();
    }
    pmf::v1::ListStreamsResponse streams;
    ASSERT_TRUE(ListStreams(running_, &streams).ok());
    ASSERT_EQ(streams.streams_size(), 1);
    EXPECT_EQ(streams.streams(0).stream_id(), own_id);
    EXPECT_EQ(streams.streams(0).frames(), 5);
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
  }
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (watcher.received() == 0 && Clock::now() < give_up) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  watcher.Stop();
  ASSERT_FALSE(watcher.frames().empty());
  EXPECT_THAT(own_id, ::testing::StartsWith("stream-"));
  EXPECT_EQ(watcher.frames().front().stream_id(), own_id);
  pmf::v1::ListStreamsResponse after;
  ASSERT_TRUE(ListStreams(running_, &after).ok());
  EXPECT_EQ(after.streams_size(), 0) << "dropped with its call";
}

// watch.max_watchers = 2: a third call at once is refused; the server stops
// at once with watchers attached (their calls end UNAVAILABLE), not after
// its shutdown grace.
TEST_F(WatchServerTest, OneWatcherTooManyIsRefusedAndShutdownEndsWatchersPromptly) {
  Watcher first(running_, WatchOf({"hall"}, 160));
  Watcher second(running_, WatchOf({}, 160));
  // Both are attached once each has had a frame.
  AnalyzeUntil(running_, video_, "hall",
               [&] { return first.received() > 0 && second.received() > 0; });
  ASSERT_GT(first.received(), 0);
  ASSERT_GT(second.received(), 0);
  const grpc::Status third = WatchStatus(running_, WatchOf({}));
  EXPECT_EQ(third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(third.error_message(), HasSubstr("watch.max_watchers"));

  const auto start = Clock::now();
  running_.server->Shutdown(std::chrono::seconds(20));
  const double stop_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  std::printf("server with 2 watchers stopped in %.0f ms\n", stop_ms);
  EXPECT_LT(stop_ms, 3000.0) << "not the 20 s grace";
  ASSERT_TRUE(first.WaitFinished(milliseconds(3000)));
  ASSERT_TRUE(second.WaitFinished(milliseconds(3000)));
  EXPECT_EQ(first.Stop().error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(second.Stop().error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST(WatchRefusalsTest, OffByDefaultNamingTheKey) {
  auto running = StartServer(ModelLessConfig());
  ASSERT_TRUE(running.ok()) << running.status();
  pmf::v1::ListStreamsResponse streams;
  const grpc::Status list = ListStreams(*running, &streams);
  EXPECT_EQ(list.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(list.error_message(), HasSubstr("watch.enabled"));
  const grpc::Status watch = WatchStatus(*running, WatchOf({}));
  EXPECT_EQ(watch.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(watch.error_message(), HasSubstr("watch.enabled"));
}

// With a token configured, watching needs it as every other call does;
// bad arguments are INVALID_ARGUMENT; in a fleet one named stream needs its
// route, several do not.
TEST(WatchRefusalsTest, TokenArgumentsAndFleetRoute) {
  const auto dir = FreshDataDir().string() + "-watch-token";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/token") << kToken;
  ServerConfig config = WatchingConfig(ModelLessConfig());
  config.access.token_file = dir + "/token";
  config.tracking.fleet_routing = true;
  auto running = StartServer(config);
  ASSERT_TRUE(running.ok()) << running.status();

  pmf::v1::ListStreamsResponse streams;
  EXPECT_EQ(ListStreams(*running, &streams).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ListStreams(*running, &streams, "not-the-token").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(ListStreams(*running, &streams, kToken).ok());
  EXPECT_EQ(WatchStatus(*running, WatchOf({})).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Let through: it runs until its deadline.
  EXPECT_EQ(WatchStatus(*running, WatchOf({}), kToken).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);

  const auto invalid = [&](const pmf::v1::WatchStreamsRequest& request, const char* says) {
    const grpc::Status status = WatchStatus(*running, request, kToken);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << says;
    EXPECT_THAT(status.error_message(), HasSubstr(says));
  };
  pmf::v1::WatchStreamsRequest request;
  request.set_max_fps(-5.0);
  invalid(request, "max_fps is -5");
  request.set_max_fps(std::numeric_limits<double>::infinity());
  invalid(request, "max_fps is inf");
  request = {};
  request.set_image_width(-480);
  invalid(request, "image_width is -480");
  invalid(WatchOf({std::string(stream::kMaxStreamIdBytes + 1, 'x')}), "stream_ids[0]");

  const grpc::Status unrouted = WatchStatus(*running, WatchOf({"hall"}), kToken);
  EXPECT_EQ(unrouted.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(unrouted.error_message(), HasSubstr("pmf-stream-id"));
  EXPECT_EQ(WatchStatus(*running, WatchOf({"hall"}), kToken, /*route=*/"hall").error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(WatchStatus(*running, WatchOf({"hall", "door"}), kToken).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED)
      << "several streams: this server's, no route";
  running->Stop();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing
