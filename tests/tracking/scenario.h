// Scripted scenarios for the people tracker: people with a ground-truth id,
// clothes and an optional face walk, stand, sit, turn their back, leave and
// return; a seeded noise model turns them into per-frame observations like
// the pipeline's; a replay feeds them to Tracker::Update and scores the result
// like CLEAR-MOT (ID switches, fragmentations, false tracks, MOTA).
//
// Positions are metres in the robot frame (x forward, y left), times seconds
// from the start of the scenario.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pmf/tracking/tracker.h"

namespace pmf::tracking::scenario {

using Point = Eigen::Vector2d;  // [m] robot frame
using Rgb = cv::Vec3b;          // 8-bit sRGB (R, G, B)

// One stretch of a person's timeline, covering [t0_s, t1_s).
struct Segment {
  enum class Kind { kWalk, kStand, kSit } kind = Kind::kStand;
  double t0_s = 0.0;  // [s]
  double t1_s = 0.0;  // [s]
  Point from = Point::Zero();
  Point to = Point::Zero();      // == from unless walking
  bool face_hidden = false;      // back turned to the robot
  bool trousers_hidden = false;  // e.g. behind a table when sitting
};

// What the robot could see of a person at one instant (before noise).
struct PersonState {
  Point position = Point::Zero();
  bool face_visible = true;
  bool trousers_visible = true;
};

struct Person {
  int id = 0;  // ground truth
  std::string name;
  Rgb shirt{0, 0, 0};
  Rgb trousers{0, 0, 0};
  // Gallery identity id of the face; nullopt = the face is never identified.
  std::optional<std::string> face_label;
  // Sorted, non-overlapping; a gap between segments is time away (no
  // observations at all).
  std::vector<Segment> segments;

  // nullopt while away.
  std::optional<PersonState> At(double t_s) const;
};

// Builds a timeline from a cursor (time, position) that each call advances:
//   PersonBuilder(1, "alice").Shirt(red).Face("id-alice")
//       .Appear(0, {2, 1}).StandUntil(5).WalkTo({2, -1}, 8).Leave()
//       .Appear(30, {2, 1}).StandUntil(40).Build();
class PersonBuilder {
 public:
  PersonBuilder(int id, std::string name);

  PersonBuilder& Shirt(Rgb rgb);
  PersonBuilder& Trousers(Rgb rgb);
  PersonBuilder& Face(std::string label);

  // Enters the scene (first time or on return) at `at`.
  PersonBuilder& Appear(double t_s, Point at);
  // From the cursor to `to`, arriving at t1_s.
  PersonBuilder& WalkTo(Point to, double t1_s);
  // An explicit walk; the cursor jumps to (t0_s, from) first.
  PersonBuilder& Walk(Point from, Point to, double t0_s, double t1_s);
  PersonBuilder& StandUntil(double t1_s);
  PersonBuilder& SitUntil(double t1_s, bool trousers_hidden = true);
  // Stands with the back to the robot: no face until t1_s.
  PersonBuilder& TurnBackUntil(double t1_s);
  // Hides the face over [t0_s, t1_s) on the segments already built, whatever
  // they are (e.g. walking away from the robot).
  PersonBuilder& FaceHidden(double t0_s, double t1_s);
  // Leaves at the cursor: nothing is observed until the next Appear.
  PersonBuilder& Leave();

  double now_s() const { return t_s_; }
  const Point& position() const { return at_; }
  Person Build() const { return person_; }

 private:
  PersonBuilder& Add(Segment::Kind kind, Point to, double t1_s, bool face_hidden,
                     bool trousers_hidden);

  Person person_;
  double t_s_ = 0.0;
  Point at_ = Point::Zero();
};

struct Scenario {
  std::string name;
  double duration_s = 0.0;        // [s]
  double rate_hz = 10.0;          // [Hz] frames (Pepper's pipeline runs at ~10 Hz)
  Rgb background{190, 180, 160};  // wall colour a wrong clothing ROI picks up
  std::vector<Person> people;
};

// How the pipeline's observations differ from the truth. Defaults are the
// project's measured or assumed error rates.
struct NoiseConfig {
  // Limb calibration error grows with distance (~1% at 1 m, 3% at 4 m, 9% at
  // 8 m, p90): sigma of the range = range_sigma_per_m * distance.
  double range_sigma_per_m = 0.03;
  // The bearing comes from the neck's pixel column, much better than the
  // range: sigma across the line of sight = bearing_sigma_per_m * distance.
  double bearing_sigma_per_m = 0.01;
  double color_sigma = 3.0;        // [8-bit units] per channel
  double wrong_color_rate = 0.05;  // a clothing ROI that is mostly background
  double face_dropout_rate = 0.2;  // facing the robot but no face identified
  double wrong_face_rate = 0.02;   // identified as somebody else
  double miss_rate = 0.05;         // the detector misses the person
  // A person more than half hidden behind a nearer one is not detected.
  bool occlusion = true;
  double body_half_width_m = 0.25;  // [m] shoulder half-width for occlusion
};

// One frame of observations (shuffled) and the truth behind each.
struct Frame {
  std::int64_t now_ms = 0;
  std::vector<Observation> observations;
  std::vector<int> truth;  // truth[i] = Person::id of observations[i]
};

// Request timestamps are epoch milliseconds; replays start at this one so
// that nothing relies on time starting at 0.
inline constexpr std::int64_t kEpochMs = 1'700'000'000'000;

// Deterministic for a given seed. Frames at t = k / rate_hz for t < duration.
std::vector<Frame> Generate(const Scenario& scenario, const NoiseConfig& noise, std::uint32_t seed);
// The same frames with the observations of each frame in another order.
std::vector<Frame> Reshuffle(std::vector<Frame> frames, std::uint32_t seed);

struct ReplayResult {
  // Per frame, person id -> id of the track its observation went to (only
  // persons observed in that frame and assigned).
  std::vector<std::map<int, std::string>> assigned;
  std::vector<std::int64_t> now_ms;
  int observations = 0;
  int tracks_created = 0;
  int unassigned = 0;  // observations Update gave no assignment
};

ReplayResult Replay(std::span<const Frame> frames, const TrackerConfig& config);

struct PersonMetrics {
  int observations = 0;
  int id_switches = 0;
  int fragmentations = 0;  // distinct track ids - 1
  std::string majority_track;
};

struct Metrics {
  int frames = 0;
  int observations = 0;  // ground-truth objects: every observation is one
  int tracks_created = 0;
  int id_switches = 0;
  int fragmentations = 0;
  int false_tracks = 0;     // never the majority track of any person
  int misses = 0;           // observations without an assignment
  int false_positives = 0;  // assigned to a track whose majority person is another
  double mota = 0.0;
  std::map<int, PersonMetrics> per_person;
};

Metrics Evaluate(const ReplayResult& replay);

// Track ids of one person over the frames where it was assigned, in order.
std::vector<std::pair<std::int64_t, std::string>> TrackIdsOf(const ReplayResult& replay,
                                                             int person_id);

void PrintHeader();
void PrintRow(const std::string& scenario, const std::string& config, const Metrics& metrics);

}  // namespace pmf::tracking::scenario
