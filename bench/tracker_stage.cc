#include "tracker_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pmf/tracking/tracker.h"

namespace pmf::bench {
namespace {

constexpr std::int64_t kFrameMs = 100;  // 10 Hz, the pipeline's rate on Pepper
constexpr double kSpacingM = 1.5;       // [m] between neighbours in the crowd
// Frames before timing: weight >= Th_w (kept 30 s) and full colour FIFOs.
constexpr int kWarmUpFrames = 20;

struct Person {
  Eigen::Vector2d position;
  cv::Vec3b shirt, trousers;
  std::string face;  // empty for people whose face is not seen
};

std::vector<Person> MakeCrowd(int people) {
  std::mt19937 rng(/*seed=*/1);
  std::uniform_int_distribution<int> code(0, 255);
  const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(people))));
  std::vector<Person> crowd(people);
  for (int i = 0; i < people; ++i) {
    Person& p = crowd[i];
    p.position = Eigen::Vector2d(1.0 + kSpacingM * (i / side), kSpacingM * (i % side - side / 2));
    // A draw per statement: argument evaluation order is unspecified.
    for (int c = 0; c < 3; ++c) p.shirt[c] = static_cast<unsigned char>(code(rng));
    for (int c = 0; c < 3; ++c) p.trousers[c] = static_cast<unsigned char>(code(rng));
    if (i % 3 == 0) p.face = "face-" + std::to_string(i);
  }
  return crowd;
}

tracking::Observation Observe(const Person& p, std::mt19937& rng) {
  std::normal_distribution<double> jitter(0.0, 0.05);  // [m] position noise
  tracking::Observation o;
  const double dx = jitter(rng);
  const double dy = jitter(rng);
  o.position = p.position + Eigen::Vector2d(dx, dy);
  o.shirt_rgb = p.shirt;
  o.trousers_rgb = p.trousers;
  if (!p.face.empty()) o.face_label = p.face;
  return o;
}

}  // namespace

Summary TimeTrackerUpdate(int observations, int live_tracks, int runs) {
  observations = std::clamp(observations, 0, live_tracks);
  const std::vector<Person> crowd = MakeCrowd(live_tracks);
  std::mt19937 rng(/*seed=*/2);
  tracking::Tracker tracker{tracking::TrackerConfig{}};
  std::int64_t now_ms = 0;
  std::vector<tracking::Observation> frame;
  for (int f = 0; f < kWarmUpFrames; ++f, now_ms += kFrameMs) {
    frame.clear();
    for (const Person& p : crowd) frame.push_back(Observe(p, rng));
    tracker.Update(frame, now_ms);
  }
  std::vector<double> samples;
  samples.reserve(runs);
  int next = 0;
  for (int run = 0; run < runs; ++run, now_ms += kFrameMs) {
    frame.clear();
    for (int i = 0; i < observations; ++i, next = (next + 1) % live_tracks) {
      frame.push_back(Observe(crowd[next], rng));
    }
    samples.push_back(Time([&] { tracker.Update(frame, now_ms); }));
  }
  return Summarise(samples);
}

}  // namespace pmf::bench
