// Each cue of general_score on hand-built tracks: the face label weights, the
// colour against the FIFO's circular mean, the low-rate gate, renormalisation.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace {

const cv::Vec3b kRed{220, 30, 30};
const cv::Vec3b kBlue{30, 40, 200};

// Shortest angle between two hues [deg].
double HueDistance(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

Track TrackWithShirt(cv::Vec3b rgb, int copies) {
  Track track;
  track.weight = copies;
  for (int i = 0; i < copies; ++i) track.shirt_colors.push_back(color::RgbToHsv(rgb));
  return track;
}

TEST(MeanColorTest, HueMeanIsCircular) {
  const std::vector<color::Hsv> colors = {{350.0f, 0.8f, 0.5f}, {10.0f, 0.6f, 0.7f}};
  const color::Hsv mean = MeanColor(colors);
  // The original plain mean gave 180 deg (cyan for two reds). With weights
  // 0.8 and 0.6 the mean leans to 350: atan2(0.8 sin(-10) + 0.6 sin 10,
  // (0.8 + 0.6) cos 10) = -1.443 deg.
  EXPECT_LT(HueDistance(mean.hue_deg, 0.0), 1.5);
  EXPECT_NEAR(HueDistance(mean.hue_deg, 358.557), 0.0, 0.01);
  EXPECT_NEAR(mean.saturation, 0.7f, 1e-6);
  EXPECT_NEAR(mean.value, 0.6f, 1e-6);
}

TEST(MeanColorTest, EqualWeights350And10GiveZero) {
  const std::vector<color::Hsv> colors = {{350.0f, 1.0f, 1.0f}, {10.0f, 1.0f, 1.0f}};
  EXPECT_LT(HueDistance(MeanColor(colors).hue_deg, 0.0), 1e-3);
  EXPECT_GE(MeanColor(colors).hue_deg, 0.0f);
  EXPECT_LT(MeanColor(colors).hue_deg, 360.0f);
}

TEST(MeanColorTest, GrayDoesNotPullTheHue) {
  // A white (saturation 0, hue 0 by convention) next to a green (120 deg).
  const std::vector<color::Hsv> colors = {{120.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 1.0f}};
  EXPECT_NEAR(MeanColor(colors).hue_deg, 120.0f, 1e-3);
  EXPECT_NEAR(MeanColor(colors).saturation, 0.5f, 1e-6);
}

TEST(MeanColorTest, EmptyIsZero) {
  const color::Hsv mean = MeanColor({});
  EXPECT_EQ(mean.hue_deg, 0.0f);
  EXPECT_EQ(mean.saturation, 0.0f);
  EXPECT_EQ(mean.value, 0.0f);
}

TEST(ColorScoreTest, SameColourScoresOneAndRedVsBlueSmall) {
  const Tracker tracker{TrackerConfig{}};
  const Track red_track = TrackWithShirt(kRed, /*copies=*/5);
  Observation red, blue;
  red.shirt_rgb = kRed;
  blue.shirt_rgb = kBlue;
  // Through HSV and back to 8 bits the mean can move by one code value.
  EXPECT_NEAR(*tracker.Score(red, red_track, 0).color, 1.0, 0.05);
  // dE2000(red, blue) is ~50: exp(-50 / 10) ~ 0.007.
  EXPECT_LT(*tracker.Score(blue, red_track, 0).color, 0.02);
}

TEST(ColorScoreTest, MeanOverRegionsPresentOnBoth) {
  const Tracker tracker{TrackerConfig{}};
  Track track = TrackWithShirt(kRed, 3);
  track.trousers_colors.push_back(color::RgbToHsv(kBlue));
  Observation shirt_only;
  shirt_only.shirt_rgb = kRed;
  const Scores one = tracker.Score(shirt_only, track, 0);
  Observation both = shirt_only;
  both.trousers_rgb = kRed;  // trousers red against blue
  const Scores two = tracker.Score(both, track, 0);
  EXPECT_NEAR(*two.color,
              (*one.color + *tracker.Score(both, TrackWithShirt(kBlue, 1), 0).color) / 2.0, 0.05);
  Observation none;
  none.trousers_rgb = kRed;
  EXPECT_FALSE(tracker.Score(none, TrackWithShirt(kRed, 3), 0).color.has_value());
}

TEST(FaceScoreTest, LabelWeightOverTheTrackTotal) {
  const Tracker tracker{TrackerConfig{}};
  Track track;
  track.faces["alice"] = {/*weight=*/3.0, /*last_ms=*/0};
  track.faces["alice-2"] = {/*weight=*/1.0, /*last_ms=*/0};
  Observation o;
  o.face_label = "alice";
  EXPECT_DOUBLE_EQ(*tracker.Score(o, track, 0).face, 0.75);
  o.face_label = "alice-2";
  EXPECT_DOUBLE_EQ(*tracker.Score(o, track, 0).face, 0.25);
  o.face_label = "bob";
  EXPECT_DOUBLE_EQ(*tracker.Score(o, track, 0).face, 0.0);
  o.face_label = "";
  EXPECT_FALSE(tracker.Score(o, track, 0).face.has_value());
  o.face_label.reset();
  EXPECT_FALSE(tracker.Score(o, track, 0).face.has_value());
  o.face_label = "alice";
  EXPECT_FALSE(tracker.Score(o, Track{}, 0).face.has_value());
}

TEST(GeneralScoreTest, RenormalisedOverPresentCues) {
  const Tracker tracker{TrackerConfig{}};
  Track track = TrackWithShirt(kRed, 1);
  track.faces["alice"] = {1.0, 0};
  Observation face_only;
  face_only.face_label = "alice";
  EXPECT_DOUBLE_EQ(tracker.Score(face_only, track, 0).general, 1.0);
  Observation face_and_blue = face_only;
  face_and_blue.shirt_rgb = kBlue;
  const Scores s = tracker.Score(face_and_blue, track, 0);
  // (0.5 * 1 + 0.15 * colour) / (0.5 + 0.15)
  EXPECT_NEAR(s.general, (0.5 + 0.15 * *s.color) / 0.65, 1e-12);
  EXPECT_FALSE(s.pose.has_value());
  EXPECT_EQ(tracker.Score(Observation{}, track, 0).general, 0.0);
}

TEST(PoseScoreTest, MissingPositionOnEitherSideIsNullopt) {
  const Tracker tracker{TrackerConfig{}};
  Track track;
  track.has_position = true;
  track.state << 1.0, 2.0, 0.0, 0.0;
  Observation without;
  EXPECT_FALSE(tracker.Score(without, track, 0).pose.has_value());
  Observation with;
  with.position = Eigen::Vector2d(1.0, 2.0);
  EXPECT_FALSE(tracker.Score(with, Track{}, 0).pose.has_value());
  EXPECT_TRUE(tracker.Score(with, track, 0).pose.has_value());
}

TEST(PoseScoreTest, LowRateUsesTheVmaxGate) {
  const TrackerConfig config;  // v_max 5 m/s, low rate beyond 1 s
  const Tracker tracker{config};
  Track track;
  track.has_position = true;
  track.state << 0.0, 0.0, 3.0, 0.0;  // the velocity is ignored by eq. 5
  track.last_seen_ms = 0;
  Observation o;
  // dt = 2 s: the gate is 5 m/s * 2 s = 10 m around the last position.
  o.position = Eigen::Vector2d(0.0, 9.9);
  EXPECT_EQ(*tracker.Score(o, track, /*now_ms=*/2000).pose, 1.0);
  o.position = Eigen::Vector2d(-10.1, 0.0);
  EXPECT_EQ(*tracker.Score(o, track, /*now_ms=*/2000).pose, 0.0);
}

}  // namespace
}  // namespace pmf::tracking
