// The tracker over frames: identities kept, new people, forgetting (per
// role), Reset, SetRole, time going backwards.
#include <algorithm>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/core/uuid.h"
#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace {

constexpr std::int64_t kFrameMs = 100;
const cv::Vec3b kRed{220, 30, 30};
const cv::Vec3b kBlue{30, 40, 200};
const cv::Vec3b kGreen{30, 180, 40};
const cv::Vec3b kGray{90, 90, 90};

Observation Person(double x, double y, cv::Vec3b shirt, cv::Vec3b trousers) {
  Observation o;
  o.position = Eigen::Vector2d(x, y);
  o.shirt_rgb = shirt;
  o.trousers_rgb = trousers;
  return o;
}

Observation Seen(double x, double y) {
  Observation o;
  o.position = Eigen::Vector2d(x, y);
  return o;
}

// One observation at t = 0; returns its track id.
std::string TrackOnce(Tracker& tracker, std::int64_t now_ms = 0) {
  const std::vector<Observation> frame = {Seen(2.0, 0.0)};
  return tracker.Update(frame, now_ms)[0].track_id;
}

class TrackerAssociationTest : public ::testing::TestWithParam<TrackerConfig::Association> {};

TEST_P(TrackerAssociationTest, TwoPeopleStayOnTheirTracks) {
  TrackerConfig config;
  config.association = GetParam();
  Tracker tracker{config};
  std::string id_a, id_b;
  for (int f = 0; f < 30; ++f) {
    const double t = f * kFrameMs / 1000.0;
    // A walks forward on the left, B walks toward the robot on the right;
    // their order in the frame alternates.
    const Observation a = Person(1.0 + 0.5 * t, 1.0, kRed, kGray);
    const Observation b = Person(4.0 - 0.5 * t, -1.0, kBlue, kGray);
    const bool swap = f % 2 == 1;
    const std::vector<Observation> frame = swap ? std::vector{b, a} : std::vector{a, b};
    const std::vector<Assignment> out = tracker.Update(frame, f * kFrameMs);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].observation, 0);
    EXPECT_EQ(out[1].observation, 1);
    const Assignment& got_a = out[swap ? 1 : 0];
    const Assignment& got_b = out[swap ? 0 : 1];
    if (f == 0) {
      EXPECT_TRUE(got_a.new_track);
      EXPECT_EQ(got_a.scores.general, 1.0);
      EXPECT_TRUE(core::IsUuidV4(got_a.track_id));
      id_a = got_a.track_id;
      id_b = got_b.track_id;
      EXPECT_NE(id_a, id_b);
      continue;
    }
    EXPECT_EQ(got_a.track_id, id_a) << "frame " << f;
    EXPECT_EQ(got_b.track_id, id_b) << "frame " << f;
    EXPECT_FALSE(got_a.new_track);
    EXPECT_GT(got_a.scores.general, config.match_threshold);
  }
  ASSERT_EQ(tracker.Tracks().size(), 2u);
  const Track* a = tracker.Find(id_a);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->weight, 30.0);
  EXPECT_EQ(a->first_seen_ms, 0);
  EXPECT_EQ(a->last_seen_ms, 29 * kFrameMs);
  EXPECT_EQ(static_cast<int>(a->shirt_colors.size()), config.color_fifo_size);  // 20 of 30
  EXPECT_TRUE(a->last_scores.pose.has_value());
}

INSTANTIATE_TEST_SUITE_P(BothMethods, TrackerAssociationTest,
                         ::testing::Values(TrackerConfig::Association::kGreedy,
                                           TrackerConfig::Association::kHungarian));

TEST(TrackerTest, NewPersonMakesANewTrack) {
  Tracker tracker{TrackerConfig{}};
  for (int f = 0; f < 5; ++f) {
    const std::vector<Observation> frame = {Person(2.0, 0.0, kRed, kGray)};
    tracker.Update(frame, f * kFrameMs);
  }
  const std::vector<Observation> frame = {Person(2.0, 0.0, kRed, kGray),
                                          Person(5.0, 3.0, kGreen, kBlue)};
  const std::vector<Assignment> out = tracker.Update(frame, 5 * kFrameMs);
  EXPECT_FALSE(out[0].new_track);
  EXPECT_TRUE(out[1].new_track);
  EXPECT_EQ(tracker.Tracks().size(), 2u);
  // Most recently seen first; same time, so by id.
  const auto tracks = tracker.Tracks();
  EXPECT_LT(tracks[0]->id, tracks[1]->id);
}

TEST(TrackerTest, ATrackTakesAtMostOneObservationPerFrame) {
  Tracker tracker{TrackerConfig{}};
  TrackOnce(tracker);
  const std::vector<Observation> twins = {Seen(2.0, 0.0), Seen(2.0, 0.0)};
  const std::vector<Assignment> out = tracker.Update(twins, kFrameMs);
  EXPECT_FALSE(out[0].new_track);  // the tie goes to the lower observation index
  EXPECT_TRUE(out[1].new_track);
  EXPECT_EQ(tracker.Tracks().size(), 2u);
}

TEST(TrackerTest, FaceLabelsAreCounted) {
  Tracker tracker{TrackerConfig{}};
  Observation o = Seen(2.0, 0.0);
  o.face_label = "alice";
  std::vector<Observation> frame = {o};
  const std::string id = tracker.Update(frame, 0)[0].track_id;
  tracker.Update(frame, 100);
  frame[0].face_label = "alice-2";
  const Assignment a = tracker.Update(frame, 200)[0];
  EXPECT_EQ(a.track_id, id);
  EXPECT_DOUBLE_EQ(*a.scores.face, 0.0);  // a label new to the track
  const Track& track = *tracker.Find(id);
  ASSERT_EQ(track.faces.size(), 2u);
  EXPECT_EQ(track.faces.at("alice").weight, 2.0);
  EXPECT_EQ(track.faces.at("alice").last_ms, 100);
  EXPECT_EQ(track.faces.at("alice-2").weight, 1.0);
}

TEST(TrackerTest, TheTracksHeightIsTheMedianOfItsLastFrames) {
  TrackerConfig config;
  config.stature_fifo_size = 4;
  Tracker tracker{config};
  std::string id;
  std::int64_t now_ms = 0;
  // One frame measured 2.5 m (a raised arm read as the head, say): the
  // median ignores it; frames without a height leave the memory alone.
  for (const std::optional<double> stature :
       {std::optional(1.70), std::optional(2.50), std::optional<double>(), std::optional(1.72),
        std::optional(1.71)}) {
    Observation o = Seen(2.0, 0.0);
    o.stature_m = stature;
    std::vector<Observation> frame = {o};
    id = tracker.Update(frame, now_ms)[0].track_id;
    now_ms += 100;
  }
  const Track& track = *tracker.Find(id);
  EXPECT_EQ(track.statures.size(), 4u);
  EXPECT_DOUBLE_EQ(MedianStature(track).value(), (1.71 + 1.72) / 2.0);
  // Beyond stature_fifo_size the oldest goes: 2.50, 1.72, 1.71, 1.69 -> 1.715.
  Observation o = Seen(2.0, 0.0);
  o.stature_m = 1.69;
  std::vector<Observation> frame = {o};
  tracker.Update(frame, now_ms);
  EXPECT_DOUBLE_EQ(MedianStature(*tracker.Find(id)).value(), (1.71 + 1.72) / 2.0);
  EXPECT_EQ(tracker.Find(id)->statures.front(), 2.50);
}

TEST(TrackerTest, ATrackWithoutHeightsHasNone) {
  Tracker tracker{TrackerConfig{}};
  std::vector<Observation> frame = {Seen(2.0, 0.0)};
  const std::string id = tracker.Update(frame, 0)[0].track_id;
  EXPECT_FALSE(MedianStature(*tracker.Find(id)).has_value());
}

TEST(TrackerTest, OneOffSightingForgottenAfterThreeSeconds) {
  Tracker tracker{TrackerConfig{}};
  TrackOnce(tracker);
  // Weight 1: kept while 30 - 10 elapsed >= 1/e, i.e. to 2.963 s.
  tracker.Update({}, 2900);
  EXPECT_EQ(tracker.Tracks().size(), 1u);
  tracker.Update({}, 3000);
  EXPECT_TRUE(tracker.Tracks().empty());
}

TEST(TrackerTest, RegularTrackKeptForThT) {
  Tracker tracker{TrackerConfig{}};
  std::string id;
  for (int f = 0; f < 10; ++f) id = TrackOnce(tracker, f * kFrameMs);  // weight 10
  ASSERT_EQ(tracker.Tracks().size(), 1u);
  const std::int64_t last_ms = 9 * kFrameMs;
  // Weight >= Th_w: kept to 30 - 1/e = 29.632 s after the last update.
  EXPECT_GE(tracker.ForgetScoreOf(*tracker.Find(id), last_ms + 29600), 0.0);
  tracker.Update({}, last_ms + 29600);
  EXPECT_EQ(tracker.Tracks().size(), 1u);
  tracker.Update({}, last_ms + 29700);
  EXPECT_TRUE(tracker.Tracks().empty());
}

TEST(TrackerTest, RoleChangesForgetting) {
  Tracker tracker{TrackerConfig{}};
  const std::string vip = TrackOnce(tracker);
  const std::string op = tracker.Update(std::vector{Seen(-3.0, 3.0)}, 0)[0].track_id;
  const std::string none = tracker.Update(std::vector{Seen(3.0, -3.0)}, 0)[0].track_id;
  ASSERT_EQ(tracker.Tracks().size(), 3u);
  EXPECT_TRUE(tracker.SetRole(vip, Role::kVip));
  EXPECT_TRUE(tracker.SetRole(op, Role::kOperator));
  EXPECT_EQ(tracker.Find(vip)->role, Role::kVip);
  // Weight 1: none goes after 2.96 s, an operator after (300 - 1/e) / 10 =
  // 29.96 s, a VIP after (600 - 1/e) / 10 = 59.96 s.
  tracker.Update({}, 10000);
  EXPECT_EQ(tracker.Find(none), nullptr);
  EXPECT_NE(tracker.Find(op), nullptr);
  tracker.Update({}, 30000);
  EXPECT_EQ(tracker.Find(op), nullptr);
  EXPECT_NE(tracker.Find(vip), nullptr);
  tracker.Update({}, 60000);
  EXPECT_EQ(tracker.Find(vip), nullptr);
}

TEST(TrackerTest, SetRoleOfUnknownIdIsFalse) {
  Tracker tracker{TrackerConfig{}};
  TrackOnce(tracker);
  EXPECT_FALSE(tracker.SetRole("00000000-0000-4000-8000-000000000000", Role::kVip));
  EXPECT_FALSE(tracker.SetRole("", Role::kOperator));
  EXPECT_EQ(tracker.Find("nope"), nullptr);
}

TEST(TrackerTest, ResetRemovesEveryTrack) {
  Tracker tracker{TrackerConfig{}};
  tracker.Update(std::vector{Seen(1.0, 0.0), Seen(3.0, 2.0), Seen(3.0, -2.0)}, 5000);
  EXPECT_EQ(tracker.Reset(), 3);
  EXPECT_TRUE(tracker.Tracks().empty());
  EXPECT_EQ(tracker.Reset(), 0);
  // The clock restarts too: a replay from t = 0 is not clamped to 5 s.
  const std::string id = TrackOnce(tracker, 0);
  EXPECT_EQ(tracker.Find(id)->first_seen_ms, 0);
}

TEST(TrackerTest, TimeGoingBackwardsIsTheLastFrameTime) {
  Tracker tracker{TrackerConfig{}};
  const std::string id = TrackOnce(tracker, 1000);
  const std::vector<Observation> late = {Seen(2.0, 0.0), Seen(-4.0, 4.0)};
  const std::vector<Assignment> out = tracker.Update(late, 400);
  EXPECT_EQ(out[0].track_id, id);
  EXPECT_EQ(tracker.Find(id)->last_seen_ms, 1000);
  ASSERT_TRUE(out[1].new_track);
  EXPECT_EQ(tracker.Find(out[1].track_id)->first_seen_ms, 1000);
  EXPECT_EQ(tracker.Find(id)->weight, 2.0);
}

TEST(TrackerTest, ObservationWithNoCuesStartsATrack) {
  Tracker tracker{TrackerConfig{}};
  tracker.Update(std::vector{Observation{}}, 0);
  // general = 0 < threshold against the cue-less track: a second track.
  const std::vector<Assignment> out = tracker.Update(std::vector{Observation{}}, 100);
  EXPECT_TRUE(out[0].new_track);
  EXPECT_EQ(tracker.Tracks().size(), 2u);
  EXPECT_FALSE(tracker.Tracks()[0]->has_position);
}

// Update skips CIEDE2000 for pairs that provably stay below the threshold;
// its choices must equal those from the full scores of every pair.
TEST_P(TrackerAssociationTest, PrunedScoringAssociatesLikeFullScoring) {
  TrackerConfig config;
  config.association = GetParam();
  Tracker tracker{config};
  std::mt19937 rng(/*seed=*/11);
  std::uniform_real_distribution<double> metres(-6.0, 6.0);
  std::uniform_int_distribution<int> code(0, 255);
  // One draw per statement: the order of draws inside one call's arguments
  // is unspecified (gcc and clang differ), and the crowd must be the same.
  const auto random_color = [&] {
    cv::Vec3b color;
    for (int c = 0; c < 3; ++c) color[c] = static_cast<unsigned char>(code(rng));
    return color;
  };
  const auto random_person = [&] {
    const cv::Vec3b shirt = random_color();
    const cv::Vec3b trousers = random_color();
    const double x = metres(rng);
    const double y = metres(rng);
    return Person(x, y, shirt, trousers);
  };
  std::vector<Observation> crowd(40);
  for (Observation& o : crowd) o = random_person();
  tracker.Update(crowd, 0);
  for (int frame = 1; frame <= 5; ++frame) {
    // Half the crowd moves a little, half are strangers.
    std::vector<Observation> seen;
    for (int i = 0; i < 10; ++i) {
      Observation o = crowd[(frame * 7 + i * 3) % crowd.size()];
      const double dx = metres(rng);
      const double dy = metres(rng);
      *o.position += Eigen::Vector2d(dx, dy) * 0.05;
      seen.push_back(o);
      seen.push_back(random_person());
    }
    const std::int64_t now_ms = frame * kFrameMs;
    const std::vector<const Track*> tracks = tracker.Tracks();
    const int rows = static_cast<int>(seen.size()), cols = static_cast<int>(tracks.size());
    std::vector<double> full(rows * cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c)
        full[r * cols + c] = tracker.Score(seen[r], *tracks[c], now_ms).general;
    }
    const std::vector<int> expected =
        GetParam() == TrackerConfig::Association::kHungarian
            ? AssignHungarian(full, rows, cols, config.match_threshold)
            : AssignGreedy(full, rows, cols, config.match_threshold);
    // Update may move the tracks: keep their ids.
    std::vector<std::string> ids;
    for (const Track* t : tracks) ids.push_back(t->id);
    const std::vector<Assignment> out = tracker.Update(seen, now_ms);
    const auto matched =
        std::count_if(expected.begin(), expected.end(), [](int c) { return c >= 0; });
    EXPECT_GE(matched, 5) << "frame " << frame;  // the test needs both outcomes
    EXPECT_LT(matched, rows) << "frame " << frame;
    for (int r = 0; r < rows; ++r) {
      if (expected[r] < 0) {
        EXPECT_TRUE(out[r].new_track) << "frame " << frame << " observation " << r;
      } else {
        EXPECT_EQ(out[r].track_id, ids[expected[r]]) << "frame " << frame << " observation " << r;
        EXPECT_DOUBLE_EQ(out[r].scores.general, full[r * cols + expected[r]]);
      }
    }
  }
}

}  // namespace
}  // namespace pmf::tracking
