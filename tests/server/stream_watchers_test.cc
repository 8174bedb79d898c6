// The hub between streams and their watchers (server/stream_watchers.h) on
// hand-built frames: a publish never waits for a watcher, a watcher keeps the
// newest frame per stream and counts the ones it let pass while it could have
// sent them, the rate limit, events kept in order, shutdown; and what a
// WatchStreams request resolves to under the server's caps.
#include "server/stream_watchers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"

#include "server/watch_config.h"
#include "server/watch_rpcs.h"

namespace pmf::server {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using ::testing::HasSubstr;

// A 640x480 camera frame of stream `stream_id` whose response carries one
// social event per entry of `event_tracks` (track ids, in order).
std::shared_ptr<const WatchedStreamFrame> Frame(const std::string& stream_id, std::int64_t number,
                                                const std::vector<std::string>& event_tracks = {}) {
  pmf::v1::AnalyzeResponse response;
  response.set_stream_id(stream_id);
  response.set_image_width(640);
  response.set_image_height(480);
  for (const std::string& track : event_tracks) {
    pmf::v1::SocialEvent* event = response.add_events();
    event->set_track_id(track);
    event->set_kind(pmf::v1::SOCIAL_EVENT_ENTERED_ZONE);
  }
  // Gray gradient: something a JPEG has to encode.
  cv::Mat image(480, 640, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) image.row(y).setTo(cv::Scalar::all(y / 2));
  return std::make_shared<const WatchedStreamFrame>(stream_id, number, image, response);
}

std::vector<std::string> EventTracks(const WatchedItem& item) {
  std::vector<std::string> tracks;
  for (const auto& event : item.events) tracks.push_back(event.track_id());
  return tracks;
}

// A watcher's next item, which the test expects to be there within 2 s.
WatchedItem NextItem(StreamWatcher& watcher) {
  auto next = watcher.Next(milliseconds(2000));
  EXPECT_TRUE(next.ok()) << next.status();
  EXPECT_TRUE(next.ok() && next->has_value()) << "no frame came due";
  return next.ok() && next->has_value() ? **next : WatchedItem{};
}

WatchRequest AllStreams(double max_fps) { return {.stream_ids = {}, .max_fps = max_fps}; }

TEST(StreamWatchersTest, PublishReturnsWhileAWatcherNeverReadsAndKeepsOnlyTheNewest) {
  StreamWatchers hub(/*max_watchers=*/2);
  auto watcher = hub.Attach(AllStreams(/*max_fps=*/60.0));
  ASSERT_TRUE(watcher.ok()) << watcher.status();
  // 500 frames of a 30 fps camera while the watcher reads nothing: each
  // publish hands over a reference and returns; nothing piles up.
  std::vector<std::shared_ptr<const WatchedStreamFrame>> frames;
  for (int i = 1; i <= 500; ++i) frames.push_back(Frame("robot", i, {absl::StrCat("t", i)}));
  const auto start = Clock::now();
  for (const auto& frame : frames) hub.Publish("robot", [&] { return frame; });
  const double publish_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - start).count() / 500;
  std::printf("publish with one watcher that never reads: %.4f ms each\n", publish_ms);
  const WatchedItem item = NextItem(**watcher);
  ASSERT_NE(item.frame, nullptr);
  EXPECT_EQ(item.frame->frame_number(), 500) << "the newest frame, not the oldest";
  // Each earlier frame was due (60 fps, nothing sent yet) and replaced.
  EXPECT_EQ(item.dropped_frames, 499);
  ASSERT_EQ(item.events.size(), 500u) << "no event is lost to the drops";
  EXPECT_EQ(item.events.front().track_id(), "t1");
  EXPECT_EQ(item.events.back().track_id(), "t500");
  // Nothing more is pending.
  auto none = (*watcher)->Next(milliseconds(20));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST(StreamWatchersTest, RateLimitSkipsFramesUncountedAndKeepsTheirEvents) {
  StreamWatchers hub(1);
  auto watcher = hub.Attach(AllStreams(/*max_fps=*/5.0));  // one per 200 ms
  ASSERT_TRUE(watcher.ok());
  hub.Publish("robot", [] { return Frame("robot", 1, {"a"}); });
  const WatchedItem first = NextItem(**watcher);
  const auto sent_first = Clock::now();
  EXPECT_EQ(first.frame->frame_number(), 1);
  // Frames 2 and 3 come before the next one is due: 2 is skipped by the
  // rate limit (not a drop), its event travels with 3.
  hub.Publish("robot", [] { return Frame("robot", 2, {"b"}); });
  auto early = (*watcher)->Next(milliseconds(50));
  ASSERT_TRUE(early.ok());
  EXPECT_FALSE(early->has_value()) << "due only 200 ms after the previous one";
  hub.Publish("robot", [] { return Frame("robot", 3, {"c", "d"}); });
  const WatchedItem second = NextItem(**watcher);
  const double gap_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - sent_first).count();
  EXPECT_EQ(second.frame->frame_number(), 3);
  EXPECT_EQ(second.dropped_frames, 0) << "the rate limit's skips are not drops";
  EXPECT_EQ(EventTracks(second), (std::vector<std::string>{"b", "c", "d"}));
  EXPECT_GE(gap_ms, 190.0) << "5 fps: 200 ms apart (less the clock's grain)";
}

TEST(StreamWatchersTest, StreamsAreLimitedApartAndFilteredByTheirIds) {
  StreamWatchers hub(2);
  auto door = hub.Attach({.stream_ids = {"door"}, .max_fps = 5.0});
  auto all = hub.Attach(AllStreams(5.0));
  ASSERT_TRUE(door.ok() && all.ok());
  int made = 0;
  hub.Publish("lobby", [&] {
    ++made;
    return Frame("lobby", 1);
  });
  hub.Publish("door", [&] {
    ++made;
    return Frame("door", 1);
  });
  EXPECT_EQ(made, 2) << "one frame per publish, shared by its watchers";
  // The door watcher never sees the lobby; the other sees both at once
  // (each stream has its own rate limit), the one waiting longest first.
  EXPECT_EQ(NextItem(**door).frame->stream_id(), "door");
  auto nothing = (*door)->Next(milliseconds(20));
  ASSERT_TRUE(nothing.ok());
  EXPECT_FALSE(nothing->has_value());
  EXPECT_EQ(NextItem(**all).frame->stream_id(), "lobby");
  EXPECT_EQ(NextItem(**all).frame->stream_id(), "door");
  // Nobody watches "garage": the frame is not even built.
  door->reset();
  all->reset();
  EXPECT_FALSE(hub.AnyAttached());
  hub.Publish("garage", [&] {
    ++made;
    return Frame("garage", 1);
  });
  EXPECT_EQ(made, 2);
}

TEST(StreamWatchersTest, AttachStopsAtTheLimitAndADetachedSlotIsFreeAgain) {
  StreamWatchers hub(/*max_watchers=*/1);
  auto first = hub.Attach(AllStreams(5.0));
  ASSERT_TRUE(first.ok());
  EXPECT_TRUE(hub.AnyAttached());
  auto second = hub.Attach(AllStreams(5.0));
  EXPECT_EQ(second.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(second.status().message()), HasSubstr("watch.max_watchers"));
  first->reset();
  EXPECT_TRUE(hub.Attach(AllStreams(5.0)).ok());
}

TEST(StreamWatchersTest, CloseWakesAWaitingWatcherAtOnceAndRefusesNewOnes) {
  StreamWatchers hub(2);
  auto watcher = hub.Attach(AllStreams(5.0));
  ASSERT_TRUE(watcher.ok());
  absl::Status ended;
  double waited_ms = 0;
  std::thread call([&] {
    const auto start = Clock::now();
    ended = (*watcher)->Next(milliseconds(10000)).status();
    waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  });
  std::this_thread::sleep_for(milliseconds(50));
  hub.Close();
  call.join();
  EXPECT_EQ(ended.code(), absl::StatusCode::kUnavailable);
  EXPECT_LT(waited_ms, 2000.0) << "woken by Close, not by its 10 s timeout";
  EXPECT_EQ(hub.Attach(AllStreams(5.0)).status().code(), absl::StatusCode::kUnavailable);
}

TEST(StreamWatchersTest, AWatcherTooFarBehindEndsRatherThanLoseEvents) {
  StreamWatchers hub(1);
  auto watcher = hub.Attach(AllStreams(5.0));
  ASSERT_TRUE(watcher.ok());
  const std::vector<std::string> many(kMaxPendingEventsPerStream + 1, "t");
  hub.Publish("robot", [&] { return Frame("robot", 1, many); });
  const auto next = (*watcher)->Next(milliseconds(100));
  EXPECT_EQ(next.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(next.status().message()), HasSubstr("\"robot\""));
}

TEST(WatchedStreamFrameTest, JpegIsDownscaledNeverUpscaledAndEncodedOncePerWidth) {
  const auto frame = Frame("robot", 1);
  auto small = frame->JpegAt(320);
  ASSERT_TRUE(small.ok()) << small.status();
  EXPECT_EQ((*small)->width, 320);
  EXPECT_EQ((*small)->height, 240) << "the aspect ratio kept";
  const std::vector<unsigned char> bytes((*small)->bytes.begin(), (*small)->bytes.end());
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 320);
  EXPECT_EQ(decoded.rows, 240);
  EXPECT_EQ(frame->JpegAt(320)->get(), small->get()) << "a second watcher shares the encode";
  auto wide = frame->JpegAt(1000);
  ASSERT_TRUE(wide.ok());
  EXPECT_EQ((*wide)->width, 640) << "never upscaled";
}

TEST(ResolveWatchRequestTest, ZeroMeansTheServersValueAndMoreIsCapped) {
  const WatchConfig config;  // 5 fps, 480 px
  pmf::v1::WatchStreamsRequest request;
  int width = -1;
  auto resolved = ResolveWatchRequest(request, config, &width);
  ASSERT_TRUE(resolved.ok()) << resolved.status();
  EXPECT_DOUBLE_EQ(resolved->max_fps, 5.0);
  EXPECT_EQ(width, 480);
  EXPECT_TRUE(resolved->stream_ids.empty());
  request.set_max_fps(2.0);
  request.set_image_width(320);
  request.add_stream_ids("door");
  resolved = ResolveWatchRequest(request, config, &width);
  ASSERT_TRUE(resolved.ok());
  EXPECT_DOUBLE_EQ(resolved->max_fps, 2.0);
  EXPECT_EQ(width, 320);
  EXPECT_TRUE(resolved->stream_ids.contains("door"));
  request.set_max_fps(100.0);
  request.set_image_width(4000);
  resolved = ResolveWatchRequest(request, config, &width);
  ASSERT_TRUE(resolved.ok());
  EXPECT_DOUBLE_EQ(resolved->max_fps, 5.0);
  EXPECT_EQ(width, 480);
  request.set_max_fps(1e-300);
  resolved = ResolveWatchRequest(request, config, &width);
  ASSERT_TRUE(resolved.ok());
  EXPECT_DOUBLE_EQ(resolved->max_fps, 0.01) << "one frame per 100 s at the slowest";
  request.set_skip_images(true);
  ASSERT_TRUE(ResolveWatchRequest(request, config, &width).ok());
  EXPECT_EQ(width, 0);
}

TEST(ResolveWatchRequestTest, BadArgumentsAreInvalidAndNamed) {
  const WatchConfig config;
  int width = 0;
  const auto code_and_message = [&](const pmf::v1::WatchStreamsRequest& request) {
    const auto resolved = ResolveWatchRequest(request, config, &width);
    EXPECT_EQ(resolved.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(resolved.status().message());
  };
  pmf::v1::WatchStreamsRequest request;
  request.set_max_fps(-1.0);
  EXPECT_THAT(code_and_message(request), HasSubstr("max_fps is -1"));
  request.set_max_fps(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(code_and_message(request), HasSubstr("max_fps"));
  request.set_max_fps(std::numeric_limits<double>::infinity());
  EXPECT_THAT(code_and_message(request), HasSubstr("max_fps"));
  request = {};
  request.set_image_width(-2);
  EXPECT_THAT(code_and_message(request), HasSubstr("image_width is -2"));
  request = {};
  request.add_stream_ids("door");
  request.add_stream_ids(std::string(200, 'x'));
  EXPECT_THAT(code_and_message(request), HasSubstr("stream_ids[1]"));
  request = {};
  request.add_stream_ids("");
  EXPECT_THAT(code_and_message(request), HasSubstr("stream_ids[0] is empty"));
}

TEST(WatchConfigTest, ValidateNamesTheKey) {
  EXPECT_TRUE(WatchConfig{}.Validate().ok());
  WatchConfig config;
  config.max_watchers = 0;
  EXPECT_THAT(std::string(config.Validate().message()), HasSubstr("watch.max_watchers is 0"));
  config = {};
  config.max_fps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(std::string(config.Validate().message()), HasSubstr("watch.max_fps is nan"));
  config = {};
  config.max_fps = 0.0;
  EXPECT_THAT(std::string(config.Validate().message()), HasSubstr("watch.max_fps is 0"));
  config = {};
  config.image_width = -1;
  EXPECT_THAT(std::string(config.Validate().message()), HasSubstr("watch.image_width is -1"));
}

}  // namespace
}  // namespace pmf::server
