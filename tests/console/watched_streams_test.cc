#include "watched_streams.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

namespace pmf::console {
namespace {

pmf::v1::WatchedFrame Frame(const std::string& stream_id, int number, int events) {
  pmf::v1::WatchedFrame frame;
  frame.set_stream_id(stream_id);
  frame.set_frame_number(number);
  for (int i = 0; i < events; ++i) {
    pmf::v1::SocialEvent* event = frame.add_events();
    event->set_track_id(absl::StrCat("t", number, "-", i));
    event->set_kind(pmf::v1::SOCIAL_EVENT_ENTERED_ZONE);
  }
  return frame;
}

TEST(WatchedStreamsTest, KeepsTheNewestFrameOfEachStream) {
  WatchedStreams streams;
  streams.Record(Frame("cam-a", 1, 0));
  streams.Record(Frame("cam-b", 1, 0));
  streams.Record(Frame("cam-a", 2, 0));
  EXPECT_EQ(streams.Latest("cam-a")->frame_number(), 2);
  EXPECT_EQ(streams.Latest("cam-b")->frame_number(), 1);
  // A null shared_ptr compared, not printed: gtest would print the message.
  EXPECT_TRUE(streams.Latest("cam-c") == nullptr);
  EXPECT_EQ(streams.StreamIds(), (std::vector<std::string>{"cam-a", "cam-b"}));
}

TEST(WatchedStreamsTest, TimelineKeepsTheNewestEventsInOrder) {
  WatchedStreams streams({.events_per_stream = 3, .streams = 8});
  streams.Record(Frame("cam", 1, 2));
  streams.Record(Frame("cam", 2, 2));
  const std::vector<pmf::v1::SocialEvent> timeline = streams.Timeline("cam");
  ASSERT_EQ(timeline.size(), 3u);
  EXPECT_EQ(timeline[0].track_id(), "t1-1");
  EXPECT_EQ(timeline[2].track_id(), "t2-1");
  EXPECT_TRUE(streams.Timeline("other").empty());
}

TEST(WatchedStreamsTest, ForgetsTheStreamUpdatedLongestAgo) {
  WatchedStreams streams({.events_per_stream = 3, .streams = 2});
  streams.Record(Frame("old", 1, 0));
  streams.Record(Frame("mid", 1, 0));
  streams.Record(Frame("old", 2, 0));
  streams.Record(Frame("new", 1, 0));
  EXPECT_TRUE(streams.Latest("mid") == nullptr);
  EXPECT_EQ(streams.StreamIds(), (std::vector<std::string>{"new", "old"}));
}

}  // namespace
}  // namespace pmf::console
