// A stream's frames through its tracker on hand-built people, and the
// registry of streams.
#include "pmf/stream/stream.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pmf/stream/streams.h"

namespace pmf::stream {
namespace {

constexpr std::int64_t kFrameMs = 100;  // 10 Hz

// Someone standing `distance_m` straight ahead, `stature_m` tall, looking
// at the robot or not.
pipeline::PersonAnalysis Someone(double distance_m, double stature_m, bool attending) {
  pipeline::PersonAnalysis person;
  person.position.emplace();
  person.position->x = distance_m;
  person.position->distance = distance_m;
  person.stature.emplace();
  person.stature->stature_m = stature_m;
  person.attention = social::Attention{.score = attending ? 0.9 : 0.1, .attending = attending};
  return person;
}

Stream MakeStream() {
  return Stream("robot-1", tracking::TrackerConfig{}, pipeline::ReuseConfig{}, SocialConfig{});
}

TEST(StreamTest, TracksAPersonAcrossFramesWithTheTracksHeight) {
  Stream stream = MakeStream();
  const TrackedFrame first = stream.Track({Someone(2.0, 1.70, true)}, 0, /*social=*/false);
  ASSERT_EQ(first.people.size(), 1u);
  const std::string id = first.people[0].track_id;
  ASSERT_FALSE(id.empty());
  const TrackedFrame second = stream.Track({Someone(2.0, 1.80, true)}, kFrameMs, false);
  ASSERT_EQ(second.people.size(), 1u);
  EXPECT_EQ(second.people[0].track_id, id) << "the same person, the same track";
  // The median of 1.70 and 1.80 (each at float precision, as reported).
  ASSERT_TRUE(second.people[0].height_m.has_value());
  EXPECT_NEAR(*second.people[0].height_m, 1.75, 1e-6);
  EXPECT_EQ(second.people[0].zone, 0) << "social cues not asked";
  EXPECT_TRUE(second.events.empty());
  ASSERT_NE(stream.LastSeenAs(id), nullptr);
  EXPECT_NEAR(*stream.LastSeenAs(id)->height_m, 1.75, 1e-6);
}

TEST(StreamTest, SocialCuesGiveZonesAndEvents) {
  Stream stream = MakeStream();
  const TrackedFrame frame = stream.Track({Someone(1.0, 1.7, true)}, 0, /*social=*/true);
  ASSERT_EQ(frame.people.size(), 1u);
  EXPECT_EQ(frame.people[0].zone, 1);
  // Entering zone 1, and facing the robot from the first frame on.
  ASSERT_EQ(frame.events.size(), 2u);
  EXPECT_EQ(frame.events[0].kind, SocialEventKind::kEnteredZone);
  EXPECT_EQ(frame.events[0].track_id, frame.people[0].track_id);
  EXPECT_EQ(frame.events[0].zone, 1);
  EXPECT_EQ(frame.events[1].kind, SocialEventKind::kStartedLooking);
  EXPECT_EQ(frame.events[1].track_id, frame.people[0].track_id);
}

TEST(StreamTest, FindsDescribesResetsAndNamesUnknownTracks) {
  Stream stream = MakeStream();
  const TrackedFrame frame = stream.Track({Someone(2.0, 1.7, true)}, 0, /*social=*/true);
  const std::string id = frame.people[0].track_id;
  PersonQuery attending;
  attending.attending = true;
  ASSERT_EQ(stream.Find(attending).size(), 1u);
  EXPECT_EQ(stream.Find(attending)[0]->id, id);
  PersonQuery waving;
  waving.waving = true;
  EXPECT_TRUE(stream.Find(waving).empty());
  ASSERT_TRUE(stream.FindTrack(id).ok());
  EXPECT_EQ(stream.FindTrack("").status().code(), absl::StatusCode::kInvalidArgument);
  const auto unknown = stream.FindTrack("nobody");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(unknown.status().message(), "no track \"nobody\" in stream \"robot-1\"");
  EXPECT_TRUE(stream.SetRole(id, tracking::Role::kVip));
  EXPECT_EQ((*stream.FindTrack(id))->role, tracking::Role::kVip);
  EXPECT_EQ(stream.Reset(), 1);
  EXPECT_EQ(stream.LastSeenAs(id), nullptr);
  EXPECT_TRUE(stream.Tracks().empty());
}

TEST(StreamTest, UntrackedPeopleKeepTheirOwnCues) {
  std::vector<pipeline::PersonAnalysis> people = {Someone(2.0, 1.7, true)};
  const std::vector<TrackedPerson> social =
      UntrackedPeople(people, /*social=*/true, social::EngagementConfig{});
  ASSERT_EQ(social.size(), 1u);
  EXPECT_TRUE(social[0].track_id.empty());
  EXPECT_EQ(social[0].zone, 2);
  EXPECT_DOUBLE_EQ(*social[0].height_m, 1.7);
  EXPECT_DOUBLE_EQ(social[0].attention->score, 0.9);
  EXPECT_EQ(UntrackedPeople(people, /*social=*/false, social::EngagementConfig{})[0].zone, 0);
}

TEST(StreamsTest, CreatesOnFirstUseRefusesUnknownAndCapsTheCount) {
  StreamsConfig config;
  config.max_streams = 1;
  Streams streams(config);
  const auto noop = [](Stream&) { return absl::OkStatus(); };
  EXPECT_EQ(streams.With("a", /*create=*/false, 0, noop).code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(streams.With("a", /*create=*/true, 0, noop).ok());
  EXPECT_TRUE(streams.With("a", /*create=*/false, 0, noop).ok());
  EXPECT_EQ(streams.With("b", /*create=*/true, 0, noop).code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(streams.With("", true, 0, noop).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(streams.With(std::string(kMaxStreamIdBytes + 1, 'x'), true, 0, noop).code(),
            absl::StatusCode::kInvalidArgument);
  streams.Drop("a");
  EXPECT_EQ(streams.size(), 0);
}

TEST(StreamsTest, DropsStreamsIdleLongerThanTheExpiry) {
  StreamsConfig config;
  config.idle_expiry_s = 1.0;
  Streams streams(config);
  const auto noop = [](Stream&) { return absl::OkStatus(); };
  ASSERT_TRUE(streams.With("a", true, /*server_now_ms=*/0, noop).ok());
  EXPECT_TRUE(streams.With("a", false, /*server_now_ms=*/1000, noop).ok()) << "not idle > 1 s";
  EXPECT_EQ(streams.With("a", false, /*server_now_ms=*/2001, noop).code(),
            absl::StatusCode::kNotFound);
}

// ListStreams' lines: frames counted on the server's clock, tracks alive,
// the most recently analysed stream first, one without a frame last.
TEST(StreamsTest, SummariesCountFramesAndTracksNewestFirst) {
  Streams streams(StreamsConfig{});
  const auto track_one = [](Stream& stream) {
    stream.Track({Someone(/*distance_m=*/2.0, /*stature_m=*/1.7, /*attending=*/true)},
                 /*t_ms=*/0, /*social=*/false);
    EXPECT_EQ(stream.CountFrame(/*server_now_ms=*/5000), 1);
    return absl::OkStatus();
  };
  const auto count = [](std::int64_t server_now_ms) {
    return [server_now_ms](Stream& stream) {
      stream.CountFrame(server_now_ms);
      return absl::OkStatus();
    };
  };
  ASSERT_TRUE(streams.With("lobby", true, 0, track_one).ok());
  ASSERT_TRUE(streams.With("door", true, 0, count(/*server_now_ms=*/6000)).ok());
  ASSERT_TRUE(streams.With("door", true, 0, count(/*server_now_ms=*/7000)).ok());
  ASSERT_TRUE(streams.With("empty", true, 0, [](Stream&) { return absl::OkStatus(); }).ok());
  const std::vector<StreamSummary> summaries = streams.Summaries();
  ASSERT_EQ(summaries.size(), 3u);
  EXPECT_EQ(summaries[0].id, "door");
  EXPECT_EQ(summaries[0].frames, 2);
  EXPECT_EQ(summaries[0].last_frame_ms, 7000);
  EXPECT_EQ(summaries[0].tracks, 0);
  EXPECT_EQ(summaries[1].id, "lobby");
  EXPECT_EQ(summaries[1].frames, 1);
  EXPECT_EQ(summaries[1].tracks, 1);
  EXPECT_EQ(summaries[2].id, "empty");
  EXPECT_EQ(summaries[2].frames, 0);
}

TEST(StreamsConfigTest, ValidateNamesTheField) {
  StreamsConfig config;
  EXPECT_TRUE(config.Validate().ok());
  config.idle_expiry_s = 0.0;
  EXPECT_EQ(config.Validate().message(), "tracking idle_expiry_s must be > 0, got 0");
  config = StreamsConfig{};
  config.max_streams = 0;
  EXPECT_EQ(config.Validate().message(), "tracking max_streams must be >= 1, got 0");
  config = StreamsConfig{};
  config.social.attention_window_ms = -1;
  EXPECT_EQ(config.Validate().message(),
            "social.attention_window_ms must be in [0, 10000], got -1");
}

}  // namespace
}  // namespace pmf::stream
