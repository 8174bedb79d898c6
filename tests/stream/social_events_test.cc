// Engagement zones and waving over a track's frames (stream/social_events.h,
// geometry/engagement.h), replayed on projected skeletons: the average adult
// walks up to Pepper's head camera (640x480, 57.2 deg, 1.15 m up), waves,
// and walks away, at 10 frames a second. The gesture stage (ClassifyGestures)
// reads each frame's arms; the position is the scenario's own (the position
// stage is tested on the same skeletons in tests/geometry).
#include "pmf/stream/social_events.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/gesture.h"

namespace pmf::stream {
namespace {

using core::KeypointId;

constexpr std::int64_t kFrameMs = 100;  // 10 Hz

geometry::CameraModel Pepper() {
  return {640, 480, geometry::DegToRad(geometry::kPepperHorizontalFovDeg),
          geometry::kPepperCameraHeightM};
}

enum class Arm { kDown, kHeldUp, kSwinging };

// The average adult with the right arm down, held up (elbow out at shoulder
// height, forearm upright) or swinging (the same, the wrist moving 0.3 m to
// either side at 2 Hz: at the turning points the forearm leans past 45
// degrees, so it is no call (Gesture::kCall) there, only a raised wrist).
geometry::Body AdultWithArm(Arm arm, double t_s) {
  geometry::Body body = geometry::AverageAdultKeypoints();
  if (arm == Arm::kDown) return body;
  auto at = [&body](KeypointId id) -> geometry::BodyPoint& {
    return body[static_cast<std::size_t>(id)];
  };
  const geometry::BodyPoint shoulder = at(KeypointId::kRightShoulder);
  at(KeypointId::kRightElbow) = {shoulder.left - 0.2, shoulder.up, 0.0};
  const double swing = arm == Arm::kSwinging ? 0.3 * std::sin(2 * std::numbers::pi * 2.0 * t_s) : 0;
  at(KeypointId::kRightWrist) = {shoulder.left - 0.2 + swing, shoulder.up + 0.25, 0.0};
  return body;
}

// One frame of the person at `distance_m` straight ahead, facing the camera.
pipeline::PersonAnalysis Frame(double distance_m, Arm arm, double t_s) {
  pipeline::PersonAnalysis person;
  person.body =
      geometry::ProjectBody(Pepper(), {distance_m, 0.0, std::numbers::pi}, AdultWithArm(arm, t_s));
  person.arms = geometry::ClassifyGestures(person.body, geometry::GestureConfig{});
  person.position.emplace();
  person.position->x = distance_m;
  person.position->distance = distance_m;
  person.position->bearing = 0.0;
  return person;
}

struct Step {
  double distance_m;
  Arm arm;
};

struct Replay {
  std::vector<SocialEvent> events;
  std::vector<bool> waving;  // per frame
};

Replay ReplaySteps(const std::vector<Step>& steps) {
  SocialEvents social;
  const SocialConfig config;
  Replay replay;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::int64_t t_ms = static_cast<std::int64_t>(i) * kFrameMs;
    const pipeline::PersonAnalysis person = Frame(steps[i].distance_m, steps[i].arm, t_ms / 1000.0);
    const SocialCues cues = social.Observe("ada", t_ms, config, person, &replay.events);
    replay.waving.push_back(cues.waving);
  }
  return replay;
}

std::string KindName(SocialEventKind kind) {
  switch (kind) {
    case SocialEventKind::kEnteredZone:
      return "ENTERED_ZONE";
    case SocialEventKind::kLeftZone:
      return "LEFT_ZONE";
    case SocialEventKind::kStartedWaving:
      return "STARTED_WAVING";
    case SocialEventKind::kStoppedWaving:
      return "STOPPED_WAVING";
    case SocialEventKind::kStartedLooking:
      return "STARTED_LOOKING";
    case SocialEventKind::kStoppedLooking:
      return "STOPPED_LOOKING";
  }
  return "?";
}

std::string Describe(const SocialEvent& event) {
  return KindName(event.kind) + " " + std::to_string(event.zone) + " at " +
         std::to_string(event.t_ms) + " ms";
}

TEST(SocialEventsTest, APersonApproachesWavesAndLeavesInOrder) {
  std::vector<Step> steps;
  for (int i = 0; i <= 27; ++i)
    steps.push_back({4.0 - 0.1 * i, Arm::kDown});                       // 4.0 -> 1.3 m, 2.7 s
  for (int i = 0; i < 20; ++i) steps.push_back({1.3, Arm::kSwinging});  // 2 s waving
  for (int i = 0; i < 30; ++i) steps.push_back({1.3, Arm::kDown});      // 3 s arm down
  for (int i = 1; i <= 27; ++i) steps.push_back({1.3 + 0.1 * i, Arm::kDown});  // back to 4.0 m
  const Replay replay = ReplaySteps(steps);
  std::vector<std::string> said;
  for (const auto& event : replay.events) {
    said.push_back(Describe(event));
    std::printf("%s\n", said.back().c_str());
  }
  // Zone boundaries 2.5 m and 1.5 m, crossed by 0.1 m (hysteresis): zone 2 is
  // entered below 2.4 m, zone 1 below 1.4 m; zone 1 is left above 1.6 m,
  // zone 2 above 2.6 m.
  const std::vector<std::string> expected_kinds = {
      "ENTERED_ZONE 3", "LEFT_ZONE 3",      "ENTERED_ZONE 2",   "LEFT_ZONE 2",
      "ENTERED_ZONE 1", "STARTED_WAVING 1", "STOPPED_WAVING 1", "LEFT_ZONE 1",
      "ENTERED_ZONE 2", "LEFT_ZONE 2",      "ENTERED_ZONE 3"};
  ASSERT_EQ(said.size(), expected_kinds.size());
  for (std::size_t i = 0; i < said.size(); ++i) {
    EXPECT_EQ(said[i].substr(0, expected_kinds[i].size()), expected_kinds[i]) << i;
  }
  auto ms = [&](std::size_t i) { return replay.events[i].t_ms; };
  EXPECT_EQ(ms(0), 0);
  EXPECT_EQ(ms(1), ms(2));  // left 3 and entered 2 on one frame
  // 4.0 - 0.1 i in floating point: 2.4 and 1.4 come out a hair above, so the
  // first frames below are 2.3 m (1.7 s) and 1.3 m (2.7 s).
  EXPECT_EQ(ms(2), 1700);
  EXPECT_EQ(ms(4), 2700);
  // Waving: swinging from frame 28 (2.8 s); said once a second of it is seen.
  EXPECT_GE(ms(5), 2800 + 1000);
  EXPECT_LE(ms(5), 2800 + 1500);
  // Arm down from 4.8 s: the wave is over once the swinging frames are a
  // minority of the 2 s window.
  EXPECT_GT(ms(6), 4800);
  EXPECT_LE(ms(6), 4800 + 2000);
  // Walking away from 7.8 s (1.4 m) at 0.1 m a frame: above 1.6 m at 8.0 s
  // (1.3 + 0.3 comes out a hair above), above 2.6 m at 9.0 s.
  EXPECT_EQ(ms(7), ms(8));
  EXPECT_GE(ms(7), 8000);
  EXPECT_LE(ms(7), 8100);
  EXPECT_EQ(ms(9), ms(10));
  EXPECT_GE(ms(9), 9000);
  EXPECT_LE(ms(9), 9100);
  for (std::size_t i = 1; i < replay.events.size(); ++i) EXPECT_GE(ms(i), ms(i - 1));
}

TEST(SocialEventsTest, ASingleRaisedHandIsNotAWaveButAHeldOneIs) {
  // One frame with the hand up among arms down: GESTURE_CALL for a moment.
  std::vector<Step> steps(30, Step{2.0, Arm::kDown});
  steps[10].arm = Arm::kHeldUp;
  Replay once = ReplaySteps(steps);
  for (const bool waving : once.waving) EXPECT_FALSE(waving);
  // Held up still for half a second: not yet; for 1.5 s: a sustained call.
  std::vector<Step> held(5, Step{2.0, Arm::kHeldUp});
  EXPECT_FALSE(ReplaySteps(held).waving.back());
  held.assign(16, Step{2.0, Arm::kHeldUp});
  EXPECT_TRUE(ReplaySteps(held).waving.back());
}

TEST(SocialEventsTest, ASwingingWristWavesBeforeItCouldCountAsASustainedCall) {
  // The swing leans the forearm past 45 degrees at its turning points, so
  // not every frame is a call: the wave is seen by its reversals.
  std::vector<Step> steps(12, Step{2.0, Arm::kSwinging});
  int calls = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    calls += Frame(2.0, Arm::kSwinging, i * kFrameMs / 1000.0).arms->right_arm ==
             geometry::Gesture::kCall;
  }
  EXPECT_LT(calls, 10) << "some frames are no call";
  EXPECT_TRUE(ReplaySteps(steps).waving.back());
}

TEST(SocialEventsTest, AForgottenTrackLeavesItsZoneAndStopsWaving) {
  SocialEvents social;
  const SocialConfig config;
  for (int i = 0; i < 16; ++i) {
    std::vector<SocialEvent> events;
    social.Observe("ada", i * kFrameMs, config, Frame(1.3, Arm::kHeldUp, i * 0.1), &events);
  }
  std::vector<SocialEvent> events;
  social.ForgetGone([](std::string_view) { return false; }, 5000, &events);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, SocialEventKind::kStoppedWaving);
  EXPECT_EQ(events[1].kind, SocialEventKind::kLeftZone);
  EXPECT_EQ(events[1].zone, 1);
  EXPECT_EQ(events[1].t_ms, 5000);
}

// Attending or not per frame through a track: what the track answers.
std::vector<bool> TrackAttention(const std::vector<bool>& frames, const SocialConfig& config,
                                 std::vector<float>* scores = nullptr) {
  SocialEvents social;
  std::vector<bool> answers;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    pipeline::PersonAnalysis person = Frame(2.0, Arm::kDown, i * kFrameMs / 1000.0);
    person.attention = social::Attention{.score = frames[i] ? 0.9f : 0.1f, .attending = frames[i]};
    std::vector<SocialEvent> events;
    const SocialCues cues =
        social.Observe("ada", static_cast<std::int64_t>(i) * kFrameMs, config, person, &events);
    answers.push_back(cues.attention->attending);
    // The float a response reports.
    if (scores != nullptr) scores->push_back(static_cast<float>(cues.attention->score));
  }
  return answers;
}

TEST(SocialEventsTest, AttentionOnATrackIgnoresAGlanceAndFollowsATurn) {
  // 1 s facing the robot with one frame's glance away (frame 5), 1 s turned
  // away, 1 s facing it again; 10 Hz, the default 0.5 s window (5 frames).
  std::vector<bool> frames(30, true);
  frames[5] = false;
  for (int i = 10; i < 20; ++i) frames[i] = false;
  std::vector<float> scores;
  const std::vector<bool> answers = TrackAttention(frames, SocialConfig{}, &scores);
  std::vector<bool> expected(30, true);
  // Turned away from frame 10: the third frame of it (12) is the majority of
  // the window; turned back at 20: again from the third frame (22).
  for (int i = 12; i < 22; ++i) expected[i] = false;
  EXPECT_EQ(answers, expected);
  EXPECT_NEAR(scores[5], (4 * 0.9f + 0.1f) / 5, 1e-6) << "the window's mean score";
  EXPECT_NEAR(scores[29], 0.9f, 1e-6);

  // A window of 0: every frame answers for itself.
  SocialConfig per_frame;
  per_frame.attention_window_ms = 0;
  EXPECT_EQ(TrackAttention(frames, per_frame), frames);

  // A frame without attention (no head seen) mid-track stays without, and
  // the frames after it answer from the frames that had one.
  SocialEvents social;
  std::vector<bool> gap_answers;
  for (int i = 0; i < 8; ++i) {
    pipeline::PersonAnalysis person = Frame(2.0, Arm::kDown, i * kFrameMs / 1000.0);
    const bool looking = i < 3;  // 3 frames facing the robot, then away
    if (i != 3) {
      person.attention = social::Attention{.score = looking ? 0.9f : 0.1f, .attending = looking};
    }
    std::vector<SocialEvent> events;
    const SocialCues cues = social.Observe("ada", i * kFrameMs, SocialConfig{}, person, &events);
    EXPECT_EQ(cues.attention.has_value(), i != 3) << "frame " << i;
    gap_answers.push_back(cues.attention.has_value() && cues.attention->attending);
  }
  // Frame 5's window (frames 1-5) holds 2 attending, 2 not and frame 3's
  // nothing: a tie, still attending; frame 6's (2-6) 1 of 4: not.
  EXPECT_EQ(gap_answers, (std::vector<bool>{true, true, true, false, true, true, false, false}));
}

// A frame whose head points `off_deg` from the camera, judged by the mesh
// with a 22-degree tolerance.
social::Attention MeshLook(double off_deg) {
  social::AttentionConfig config;
  config.tolerance_deg = 22.0;
  return social::AttentionFromHead(
      social::HeadAngles{.yaw_deg = off_deg, .off_camera_deg = off_deg}, config);
}

TEST(SocialEventsTest, LookingEventsHaveHysteresisPastTheTolerance) {
  // Per frame (no window), hysteresis 5 degrees: a head turning from 30 to
  // 10 degrees off the camera, then drifting back out to 25 and 30.
  SocialConfig config;
  config.attention_window_ms = 0;
  config.looking_hysteresis_deg = 5.0;
  const std::vector<double> off = {30, 23, 21, 10, 24, 26.5, 21, 30};
  SocialEvents social;
  std::vector<std::string> kinds;
  std::vector<bool> answers;
  for (std::size_t i = 0; i < off.size(); ++i) {
    pipeline::PersonAnalysis person = Frame(2.0, Arm::kDown, i * kFrameMs / 1000.0);
    person.attention = MeshLook(off[i]);
    std::vector<SocialEvent> events;
    const SocialCues cues =
        social.Observe("ada", static_cast<std::int64_t>(i) * kFrameMs, config, person, &events);
    answers.push_back(cues.attention->attending);
    for (const SocialEvent& event : events) {
      if (event.kind == SocialEventKind::kStartedLooking ||
          event.kind == SocialEventKind::kStoppedLooking) {
        kinds.push_back(KindName(event.kind) + "@" + std::to_string(i));
      }
    }
    // The frame's angles come through the smoothing.
    ASSERT_TRUE(cues.attention->head.has_value());
    EXPECT_DOUBLE_EQ(cues.attention->head->off_camera_deg, off[i]);
  }
  // 23 is past 22: not yet; 21 starts; 24 (< 27) keeps it; 26.5 (< 27) too;
  // 30 stops it.
  EXPECT_EQ(answers, (std::vector<bool>{false, false, true, true, true, true, true, false}));
  EXPECT_EQ(kinds, (std::vector<std::string>{"STARTED_LOOKING@2", "STOPPED_LOOKING@7"}));

  // Without hysteresis 24 already stops it.
  config.looking_hysteresis_deg = 0.0;
  SocialEvents strict;
  std::vector<bool> strict_answers;
  for (std::size_t i = 0; i < off.size(); ++i) {
    pipeline::PersonAnalysis person = Frame(2.0, Arm::kDown, i * kFrameMs / 1000.0);
    person.attention = MeshLook(off[i]);
    std::vector<SocialEvent> events;
    strict_answers.push_back(
        strict.Observe("ada", static_cast<std::int64_t>(i) * kFrameMs, config, person, &events)
            .attention->attending);
  }
  EXPECT_EQ(strict_answers,
            (std::vector<bool>{false, false, true, true, false, false, true, false}));

  // A track forgotten while attending stops looking.
  SocialEvents forgotten;
  pipeline::PersonAnalysis person = Frame(2.0, Arm::kDown, 0.0);
  person.attention = MeshLook(5.0);
  std::vector<SocialEvent> events;
  forgotten.Observe("ada", 0, config, person, &events);
  events.clear();
  forgotten.ForgetGone([](std::string_view) { return false; }, 1000, &events);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, SocialEventKind::kStoppedLooking);
  EXPECT_EQ(events.front().t_ms, 1000);

  SocialConfig bad;
  bad.looking_hysteresis_deg = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(SocialEventsTest, ATieInTheWindowKeepsTheAnswerBefore) {
  // A 0.4 s window holds 4 frames: 2 attending and 2 not is a tie.
  SocialConfig config;
  config.attention_window_ms = 400;
  EXPECT_EQ(TrackAttention({true, true, false, false}, config),
            (std::vector<bool>{true, true, true, true}));
  EXPECT_EQ(TrackAttention({false, false, true, true}, config),
            (std::vector<bool>{false, false, false, false}));
}

TEST(SocialEventsTest, ZonesFollowTheConfiguredRadiiAndAngle) {
  const social::EngagementConfig zones;
  EXPECT_EQ(social::EngagementZone(1.0, 0.0, 0, zones), 1);
  EXPECT_EQ(social::EngagementZone(2.0, 0.0, 0, zones), 2);
  EXPECT_EQ(social::EngagementZone(3.0, 0.0, 0, zones), 3);
  // Near but 60 degrees off the axis: outside the 90-degree cone.
  EXPECT_EQ(social::EngagementZone(1.0, geometry::DegToRad(60.0), 0, zones), 3);
  // Hysteresis: at 1.55 m one who was in zone 1 stays, one from zone 2 does not enter.
  EXPECT_EQ(social::EngagementZone(1.55, 0.0, 1, zones), 1);
  EXPECT_EQ(social::EngagementZone(1.45, 0.0, 2, zones), 2);
  EXPECT_EQ(social::EngagementZone(1.35, 0.0, 2, zones), 1);
}

}  // namespace
}  // namespace pmf::stream
