// The constant-velocity Kalman filter behind the pose score, seen through the
// tracker: it learns a walker's velocity, predicts where they will be, and
// the scoring of other pairs leaves every track's state alone.
#include <vector>

#include <gtest/gtest.h>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking {
namespace {

constexpr std::int64_t kFrameMs = 100;  // 10 Hz, well under low_rate_dt_s

Observation At(double x, double y) {
  Observation o;
  o.position = Eigen::Vector2d(x, y);
  return o;
}

// A walker at 1 m/s along x from (1, 0), one frame per 100 ms; returns the
// time of the last frame.
std::int64_t Walk(Tracker& tracker, int frames) {
  std::int64_t now_ms = 0;
  for (int f = 0; f < frames; ++f) {
    now_ms = f * kFrameMs;
    const std::vector<Observation> frame = {At(1.0 + now_ms / 1000.0, 0.0)};
    tracker.Update(frame, now_ms);
  }
  return now_ms;
}

TEST(KalmanFilterTest, ConstantVelocityIsLearnedAndPredicted) {
  Tracker tracker{TrackerConfig{}};
  const std::int64_t last_ms = Walk(tracker, /*frames=*/30);
  ASSERT_EQ(tracker.Tracks().size(), 1u);
  const Track& track = *tracker.Tracks()[0];
  // Noise-free measurements: the estimate converges to the true state.
  EXPECT_NEAR(track.state[0], 1.0 + last_ms / 1000.0, 0.02);  // [m]
  EXPECT_NEAR(track.state[2], 1.0, 0.05);                     // [m/s]
  EXPECT_NEAR(track.state[3], 0.0, 0.05);                     // [m/s]

  // Half a second later the walker is 0.5 m further; the prediction is
  // there, so the pose score is near 1, while the last position scores less.
  const std::int64_t now_ms = last_ms + 500;
  const double x_now = 1.0 + now_ms / 1000.0;
  const double ahead = *tracker.Score(At(x_now, 0.0), track, now_ms).pose;
  const double behind = *tracker.Score(At(x_now - 0.5, 0.0), track, now_ms).pose;
  EXPECT_GT(ahead, 0.95);
  EXPECT_LT(behind, ahead);
}

TEST(KalmanFilterTest, FarObservationScoresNearZero) {
  Tracker tracker{TrackerConfig{}};
  const std::int64_t last_ms = Walk(tracker, /*frames=*/10);
  const Track& track = *tracker.Tracks()[0];
  // 4 m to the side, 0.1 s later: Mahalanobis d ~ 4 / 0.45 (measurement
  // 0.3 m plus the filter's own spread), exp(-0.5 d^2) < 1e-10.
  const Scores s = tracker.Score(At(track.state[0], 4.0), track, last_ms + kFrameMs);
  EXPECT_LT(*s.pose, 1e-6);
}

TEST(KalmanFilterTest, PredictionUncertaintyGrowsWithTime) {
  Tracker tracker{TrackerConfig{}};
  const std::int64_t last_ms = Walk(tracker, /*frames=*/10);
  const Track& track = *tracker.Tracks()[0];
  const double x = track.state[0], vx = track.state[2];
  // 0.8 m off the predicted path: more plausible after 0.9 s than after 0.1 s.
  const double soon = *tracker.Score(At(x + vx * 0.1, 0.8), track, last_ms + 100).pose;
  const double later = *tracker.Score(At(x + vx * 0.9, 0.8), track, last_ms + 900).pose;
  EXPECT_LT(soon, later);
}

TEST(KalmanFilterTest, OnlyTheMatchedTrackChangesState) {
  Tracker tracker{TrackerConfig{}};
  const std::vector<Observation> both = {At(0.0, 2.0), At(0.0, -2.0)};
  tracker.Update(both, 0);
  const std::vector<Observation> first_only = {At(0.1, 2.0)};
  const auto a = tracker.Update(first_only, 100);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_FALSE(a[0].new_track);
  for (const Track* t : tracker.Tracks()) {
    if (t->id == a[0].track_id) {
      EXPECT_GT(t->state[0], 0.0);
    } else {
      // Scored against (0.1, 2) but kept as created: at (0, -2), at rest.
      EXPECT_EQ(t->state, Eigen::Vector4d(0.0, -2.0, 0.0, 0.0));
      EXPECT_EQ(t->last_seen_ms, 0);
    }
  }
}

}  // namespace
}  // namespace pmf::tracking
