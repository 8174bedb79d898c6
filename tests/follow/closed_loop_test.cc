// The follow controller in a closed loop (paper 000 section 4.3): a simulated
// person walks a path with turns at 0.3-0.6 m/s; a simulated camera sees them
// with Gaussian noise only inside its field of view and range and when not
// occluded; a unicycle robot integrates each command over one cycle and
// reports perfect odometry (the paper, too, neglects odometry drift over a
// short run, section 2.2). Each scenario runs at a 100 ms cycle and at the
// paper's 500 ms, over kSeeds fixed noise seeds (one seed can hide or fake a
// failure; the batch shows the rate), prints what it measured and asserts
// bounds set from those measurements with some margin.
//
// World frame = odometry frame: the robot starts at rest at the origin
// facing +x.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "pmf/follow/follow_controller.h"

namespace pmf::follow {
namespace {

constexpr double kEpsilon = 1e-9;         // rounding slack on the limits
constexpr int kSeeds = 20;                // noise seeds 1..kSeeds per scenario and cycle
constexpr double kCycles[] = {0.1, 0.5};  // [s] controller periods; 0.5 s: paper 2.2

// A person's walk: straight legs at constant speed between waypoints, and
// pauses; corners are rounded (see At).
class Walk {
 public:
  // corner_s: [s] half the time the walker takes to round a corner or to
  // stop (0 = turn on the spot, stop dead). 0.75 s: about two strides.
  explicit Walk(FloorPoint start, double corner_s = 0.75)
      : end_(std::move(start)), corner_s_(corner_s) {}

  Walk& StandFor(double duration_s) {
    legs_.push_back({end_s_, end_s_ + duration_s, end_, end_});
    end_s_ += duration_s;
    return *this;
  }

  Walk& To(const FloorPoint& to, double speed_mps) {
    const double duration_s = (to - end_).norm() / speed_mps;
    legs_.push_back({end_s_, end_s_ + duration_s, end_, to});
    end_s_ += duration_s;
    end_ = to;
    return *this;
  }

  // Where the walker is at t_s: the polyline position averaged over
  // +-corner_s. People round corners rather than turn on the spot; the
  // average cuts each corner over 2 corner_s with bounded acceleration.
  FloorPoint At(double t_s) const {
    if (corner_s_ <= 0.0) return OnPolyline(t_s);
    FloorPoint sum = FloorPoint::Zero();
    for (int i = 0; i < kCornerSamples; ++i) {
      sum += OnPolyline(t_s - corner_s_ + 2.0 * corner_s_ * i / (kCornerSamples - 1));
    }
    return sum / kCornerSamples;
  }

  double duration_s() const { return end_s_; }

 private:
  static constexpr int kCornerSamples = 31;

  struct Leg {
    double t0_s, t1_s;
    FloorPoint from, to;
  };

  FloorPoint OnPolyline(double t_s) const {
    if (legs_.empty() || t_s <= 0.0) return legs_.empty() ? end_ : legs_.front().from;
    for (const Leg& leg : legs_) {
      if (t_s < leg.t1_s) {
        const double u = std::clamp((t_s - leg.t0_s) / (leg.t1_s - leg.t0_s), 0.0, 1.0);
        return leg.from + u * (leg.to - leg.from);
      }
    }
    return end_;
  }

  std::vector<Leg> legs_;
  FloorPoint end_;
  double corner_s_;
  double end_s_ = 0.0;
};

// The paper's route in miniature (36 s): a wait while the robot closes in
// from 2 m, a straight at 0.4 m/s (t = 2-12 s), a 90-degree left at 0.5 m/s,
// a 45-degree right at 0.6 m/s, a 90-degree right slowing to 0.3 m/s, a stop.
// Speeds bracket the paper's 0.3 m/s average (section 4.3).
Walk TurningWalk() {
  Walk walk(FloorPoint(2.0, 0.0));
  walk.StandFor(2.0)
      .To(FloorPoint(6.0, 0.0), 0.4)
      .To(FloorPoint(6.0, 3.0), 0.5)
      .To(FloorPoint(8.0, 5.0), 0.6)
      .To(FloorPoint(10.0, 3.0), 0.3)
      .StandFor(4.0);
  return walk;
}

struct Camera {
  // [rad] half the horizontal field of view: +-30 degrees, narrower than the
  // paper's 2.5 mm Bumblebee2 lens, so the turns really test the controller.
  double half_fov_rad = 30.0 * std::numbers::pi / 180.0;
  double min_range_m = 0.5;  // [m] closer, the person does not fit in the image
  double max_range_m = 5.0;  // [m] farther, stereo depth and SIFT give out
  double noise_m = 0.08;     // [m] std per axis of the measured floor position
  // Probability that a visible target is not identified in a frame (the
  // paper's failed identification, #202).
  double miss_probability = 0.0;
};

struct Scenario {
  std::string name;
  Walk walk = TurningWalk();
  double duration_s = 0.0;  // [s] simulated
  double cycle_s = 0.1;     // [s] controller period
  Camera camera;
  std::vector<std::pair<double, double>> occlusions;             // [t0_s, t1_s): unseen
  double leaves_at_s = std::numeric_limits<double>::infinity();  // unseen from then on
  unsigned seed = 1;
};

struct Step {
  double t_s = 0.0;
  FollowOutput output;
  double distance_m = 0.0;  // [m] true robot-target distance at t_s
};

// Exact unicycle arc over dt_s with constant (v, w).
Odometry Drive(const Odometry& pose, const VelocityCommand& command, double dt_s) {
  const double v = command.linear_mps, w = command.angular_radps;
  Odometry next = pose;
  next.theta_rad = pose.theta_rad + w * dt_s;
  if (std::fabs(w) < 1e-9) {
    next.x_m += v * dt_s * std::cos(pose.theta_rad);
    next.y_m += v * dt_s * std::sin(pose.theta_rad);
  } else {
    next.x_m += v / w * (std::sin(next.theta_rad) - std::sin(pose.theta_rad));
    next.y_m -= v / w * (std::cos(next.theta_rad) - std::cos(pose.theta_rad));
  }
  return next;
}

bool Hidden(const Scenario& scenario, double t_s) {
  if (t_s >= scenario.leaves_at_s) return true;
  for (const auto& [t0_s, t1_s] : scenario.occlusions) {
    if (t_s >= t0_s && t_s < t1_s) return true;
  }
  return false;
}

bool InView(const Camera& camera, const FloorPoint& robot_frame) {
  const double range = robot_frame.norm();
  const double bearing = std::atan2(robot_frame.y(), robot_frame.x());
  return range >= camera.min_range_m && range <= camera.max_range_m &&
         std::fabs(bearing) <= camera.half_fov_rad;
}

std::vector<Step> Simulate(const Scenario& scenario, const FollowConfig& config) {
  auto controller = FollowController::Create(config);
  EXPECT_TRUE(controller.ok()) << controller.status();
  std::mt19937 rng(scenario.seed);
  std::normal_distribution<double> noise(0.0, scenario.camera.noise_m);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Odometry pose;
  std::vector<Step> steps;
  const int cycles = static_cast<int>(std::lround(scenario.duration_s / scenario.cycle_s));
  for (int k = 0; k <= cycles; ++k) {
    Step step;
    step.t_s = k * scenario.cycle_s;
    const FloorPoint truth = OdometryToRobot(pose, scenario.walk.At(step.t_s));
    step.distance_m = truth.norm();
    const bool visible = InView(scenario.camera, truth) && !Hidden(scenario, step.t_s);
    const bool missed = uniform(rng) < scenario.camera.miss_probability;
    std::optional<TargetObservation> observation;
    if (visible && !missed) {
      observation = TargetObservation{truth.x() + noise(rng), truth.y() + noise(rng), 2.0};
    }
    step.output = (*controller)->Update(step.t_s, pose, observation);
    pose = Drive(pose, step.output.command, scenario.cycle_s);
    steps.push_back(std::move(step));
  }
  return steps;
}

struct Metrics {
  double approach_end_s = -1.0;  // [s] first time within 0.1 m of the desired distance
  double mean_error_m = 0.0;     // [m] mean |distance - desired| after the approach
  double max_error_m = 0.0;      // [m] max of the same
  double min_distance_m = std::numeric_limits<double>::infinity();  // [m]
  double max_linear_mps = 0.0, max_angular_radps = 0.0;
  double max_linear_accel_mps2 = 0.0, max_angular_accel_radps2 = 0.0;  // |change| / dt
};

void MeasureCommands(const std::vector<Step>& steps, Metrics* m) {
  VelocityCommand previous;  // at rest before the first frame
  double previous_t_s = 0.0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const VelocityCommand& c = steps[k].output.command;
    m->max_linear_mps = std::max(m->max_linear_mps, std::fabs(c.linear_mps));
    m->max_angular_radps = std::max(m->max_angular_radps, std::fabs(c.angular_radps));
    if (k > 0) {
      const double dt_s = steps[k].t_s - previous_t_s;
      m->max_linear_accel_mps2 =
          std::max(m->max_linear_accel_mps2, std::fabs(c.linear_mps - previous.linear_mps) / dt_s);
      m->max_angular_accel_radps2 = std::max(
          m->max_angular_accel_radps2, std::fabs(c.angular_radps - previous.angular_radps) / dt_s);
    }
    previous = c;
    previous_t_s = steps[k].t_s;
  }
}

// Distance errors over [approach end, until_s); commands over the whole run.
Metrics Measure(const std::vector<Step>& steps, double desired_distance_m, double until_s) {
  Metrics m;
  MeasureCommands(steps, &m);
  int counted = 0;
  for (const Step& step : steps) {
    if (step.t_s >= until_s) break;
    m.min_distance_m = std::min(m.min_distance_m, step.distance_m);
    const double error = std::fabs(step.distance_m - desired_distance_m);
    if (m.approach_end_s < 0.0 && error < 0.1) m.approach_end_s = step.t_s;
    if (m.approach_end_s < 0.0) continue;
    m.mean_error_m += error;
    m.max_error_m = std::max(m.max_error_m, error);
    ++counted;
  }
  if (counted > 0) m.mean_error_m /= counted;
  return m;
}

struct SimRun {
  std::vector<Step> steps;
  Metrics metrics;
};

// Seeds 1..kSeeds of `scenario`.
std::vector<SimRun> RunSeeds(Scenario scenario, const FollowConfig& config, double until_s) {
  std::vector<SimRun> runs;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    scenario.seed = static_cast<unsigned>(seed);
    SimRun run;
    run.steps = Simulate(scenario, config);
    run.metrics = Measure(run.steps, config.desired_distance_m, until_s);
    runs.push_back(std::move(run));
  }
  return runs;
}

// Over the runs `kept` selects: errors averaged (mean) or worst (max,
// approach); over all runs: the worst speeds and accelerations.
struct Summary {
  int runs = 0, kept = 0;
  double mean_error_m = 0.0, max_error_m = 0.0, worst_approach_s = 0.0;
  double min_distance_m = std::numeric_limits<double>::infinity();
  Metrics commands;  // the max_* fields, over all runs
};

template <typename Kept>
Summary Summarise(const std::vector<SimRun>& runs, Kept kept) {
  Summary s;
  for (const SimRun& run : runs) {
    const Metrics& m = run.metrics;
    ++s.runs;
    s.commands.max_linear_mps = std::max(s.commands.max_linear_mps, m.max_linear_mps);
    s.commands.max_angular_radps = std::max(s.commands.max_angular_radps, m.max_angular_radps);
    s.commands.max_linear_accel_mps2 =
        std::max(s.commands.max_linear_accel_mps2, m.max_linear_accel_mps2);
    s.commands.max_angular_accel_radps2 =
        std::max(s.commands.max_angular_accel_radps2, m.max_angular_accel_radps2);
    if (!kept(run)) continue;
    ++s.kept;
    s.mean_error_m += m.mean_error_m;
    s.max_error_m = std::max(s.max_error_m, m.max_error_m);
    s.worst_approach_s = std::max(s.worst_approach_s, m.approach_end_s);
    s.min_distance_m = std::min(s.min_distance_m, m.min_distance_m);
  }
  if (s.kept > 0) s.mean_error_m /= s.kept;
  return s;
}

void Print(const char* name, double cycle_s, const Summary& s) {
  std::printf(
      "closed loop %-9s cycle %.1f s: kept the target %d/%d; |d - desired| mean %.3f m, max "
      "%.3f m; approach <= %.1f s; min distance %.2f m; max |v| %.3f m/s, |w| %.3f rad/s, "
      "|dv/dt| %.3f m/s^2, |dw/dt| %.3f rad/s^2\n",
      name, cycle_s, s.kept, s.runs, s.mean_error_m, s.max_error_m, s.worst_approach_s,
      s.min_distance_m, s.commands.max_linear_mps, s.commands.max_angular_radps,
      s.commands.max_linear_accel_mps2, s.commands.max_angular_accel_radps2);
}

// Every command within the speed limits, every step within the acceleration
// limits from rest, never backwards (max_reverse_mps = 0), no input errors.
void ExpectWithinLimits(const std::vector<SimRun>& runs, const FollowConfig& config) {
  for (const SimRun& run : runs) {
    const Metrics& m = run.metrics;
    ASSERT_FALSE(run.steps.empty());
    EXPECT_EQ(run.steps.front().output.command.linear_mps, 0.0);
    EXPECT_EQ(run.steps.front().output.command.angular_radps, 0.0);
    EXPECT_LE(m.max_linear_mps, config.max_linear_mps + kEpsilon);
    EXPECT_LE(m.max_angular_radps, config.max_angular_radps + kEpsilon);
    EXPECT_LE(m.max_linear_accel_mps2, config.max_linear_accel_mps2 + 1e-6);
    EXPECT_LE(m.max_angular_accel_radps2, config.max_angular_accel_radps2 + 1e-6);
    for (const Step& step : run.steps) {
      ASSERT_GE(step.output.command.linear_mps, -kEpsilon) << step.t_s;
      ASSERT_TRUE(step.output.input_status.ok()) << step.t_s;
    }
  }
}

// Never LOST between the first sighting and until_s (PREDICTING across a
// miss is fine): the target was not lost, even for a while, by then.
bool KeptUntil(const SimRun& run, double until_s) {
  bool seen = false;
  for (const Step& step : run.steps) {
    if (step.t_s >= until_s) break;
    seen = seen || step.output.target_seen;
    if (seen && step.output.state == FollowState::kLost) return false;
  }
  return seen;
}

bool KeptToTheEnd(const SimRun& run) {
  return KeptUntil(run, std::numeric_limits<double>::infinity());
}

bool EndsStill(const SimRun& run) {
  const VelocityCommand& c = run.steps.back().output.command;
  return c.linear_mps == 0.0 && c.angular_radps == 0.0;
}

FollowConfig ConfigFor(double cycle_s) {
  FollowConfig config;
  config.cycle_s = cycle_s;
  return config;
}

TEST(ClosedLoopTest, PathWithTurns) {
  for (const double cycle_s : kCycles) {
    Scenario scenario;
    scenario.name = "turns";
    scenario.duration_s = scenario.walk.duration_s();
    scenario.cycle_s = cycle_s;
    scenario.camera.miss_probability = 0.1;
    const FollowConfig config = ConfigFor(cycle_s);
    const std::vector<SimRun> runs =
        RunSeeds(scenario, config, std::numeric_limits<double>::infinity());
    const Summary s = Summarise(runs, KeptToTheEnd);
    Print(scenario.name.c_str(), cycle_s, s);
    ExpectWithinLimits(runs, config);
    for (const SimRun& run : runs) {
      if (KeptToTheEnd(run)) {
        // Settled, nearly still, between min_distance_m and a little beyond
        // the desired distance: never reversing, the robot keeps what it
        // overshot when the walker stopped.
        EXPECT_GT(run.steps.back().distance_m, config.min_distance_m);
        EXPECT_LT(run.steps.back().distance_m, config.desired_distance_m + 0.25);
        EXPECT_LT(std::fabs(run.steps.back().output.command.linear_mps), 0.1);
      } else if (run.steps.back().output.state == FollowState::kLost) {
        // A run that lost the target for good ends waiting, still.
        EXPECT_TRUE(EndsStill(run));
      }
    }
    const bool fast = cycle_s < 0.3;
    // 500 ms: a missed identification at a corner, with the walker already
    // near the edge of the +-30 degree view, can lose them: the prediction
    // goes straight on while they turned (measured 2/20 runs; 6/50 over 50
    // seeds).
    EXPECT_GE(s.kept, fast ? kSeeds : kSeeds - 3) << cycle_s;
    EXPECT_LT(s.mean_error_m, fast ? 0.10 : 0.15) << cycle_s;
    EXPECT_LT(s.max_error_m, fast ? 0.50 : 0.60) << cycle_s;
    EXPECT_LT(s.worst_approach_s, 12.0) << cycle_s;
    EXPECT_GT(s.min_distance_m, fast ? 0.7 : 0.6) << cycle_s;
  }
}

TEST(ClosedLoopTest, OcclusionIsBridgedByPrediction) {
  // 2 s hidden in the middle of the first straight (the person walks at
  // 0.4 m/s from t = 2 s to 12 s), as by the paper's passer-by (#151-158).
  constexpr double kOcclusionStart = 6.0, kOcclusionEnd = 8.0;  // [s]
  for (const double cycle_s : kCycles) {
    Scenario scenario;
    scenario.name = "occlusion";
    scenario.duration_s = scenario.walk.duration_s();
    scenario.cycle_s = cycle_s;
    scenario.occlusions = {{kOcclusionStart, kOcclusionEnd}};
    const FollowConfig config = ConfigFor(cycle_s);
    const std::vector<SimRun> runs =
        RunSeeds(scenario, config, std::numeric_limits<double>::infinity());
    double min_speed_hidden = std::numeric_limits<double>::infinity();
    double slowest_reacquisition_s = 0.0;
    for (const SimRun& run : runs) {
      double reacquired_s = -1.0;
      for (const Step& step : run.steps) {
        if (step.t_s >= kOcclusionStart && step.t_s < kOcclusionEnd) {
          // Driving on toward the prediction, not stopping.
          EXPECT_EQ(step.output.state, FollowState::kPredicting) << step.t_s;
          min_speed_hidden = std::min(min_speed_hidden, step.output.command.linear_mps);
        }
        if (step.t_s >= kOcclusionEnd && reacquired_s < 0.0 &&
            step.output.state == FollowState::kFollowing) {
          reacquired_s = step.t_s;
        }
      }
      ASSERT_GE(reacquired_s, 0.0) << cycle_s;
      slowest_reacquisition_s = std::max(slowest_reacquisition_s, reacquired_s - kOcclusionEnd);
      EXPECT_EQ(run.steps.back().output.state, FollowState::kFollowing);
    }
    const Summary s = Summarise(runs, KeptToTheEnd);
    Print(scenario.name.c_str(), cycle_s, s);
    EXPECT_EQ(s.kept, kSeeds) << cycle_s;
    std::printf(
        "closed loop occlusion cycle %.1f s: min speed while hidden %.3f m/s; re-acquired at "
        "most %.1f s after the occlusion\n",
        cycle_s, min_speed_hidden, slowest_reacquisition_s);
    ExpectWithinLimits(runs, config);
    const bool fast = cycle_s < 0.3;
    // The walker does 0.4 m/s; the robot keeps at least 0.15 m/s toward the
    // prediction (measured 0.35 m/s at 100 ms, 0.23 m/s at 500 ms).
    EXPECT_GT(min_speed_hidden, 0.15) << cycle_s;
    EXPECT_LE(slowest_reacquisition_s, cycle_s + kEpsilon) << cycle_s;  // the first frame
    EXPECT_LT(s.mean_error_m, fast ? 0.10 : 0.15) << cycle_s;
    EXPECT_LT(s.max_error_m, fast ? 0.50 : 0.60) << cycle_s;
    EXPECT_GT(s.min_distance_m, fast ? 0.7 : 0.6) << cycle_s;
  }
}

TEST(ClosedLoopTest, TargetLeavesAndTheRobotStopsLost) {
  // Out of sight for good at 14 s, 2 s into the walk up the 90-degree left
  // (as through a door); 16 s more are simulated.
  constexpr double kLeavesAt = 14.0;  // [s]
  for (const double cycle_s : kCycles) {
    Scenario scenario;
    scenario.name = "leaves";
    scenario.duration_s = kLeavesAt + 16.0;
    scenario.cycle_s = cycle_s;
    scenario.leaves_at_s = kLeavesAt;
    const FollowConfig config = ConfigFor(cycle_s);
    const std::vector<SimRun> runs = RunSeeds(scenario, config, kLeavesAt);
    double latest_lost_s = 0.0, latest_still_s = 0.0;
    for (const SimRun& run : runs) {
      double lost_s = -1.0, still_s = -1.0;
      for (const Step& step : run.steps) {
        if (step.t_s < kLeavesAt) continue;
        EXPECT_NE(step.output.state, FollowState::kFollowing) << step.t_s;
        if (lost_s < 0.0 && step.output.state == FollowState::kLost) lost_s = step.t_s;
        if (lost_s >= 0.0) {
          EXPECT_EQ(step.output.state, FollowState::kLost) << step.t_s;
        }
        const VelocityCommand& c = step.output.command;
        const bool still = c.linear_mps == 0.0 && c.angular_radps == 0.0;
        if (still_s >= 0.0) {
          EXPECT_TRUE(still) << step.t_s;  // and stays still
        }
        if (lost_s >= 0.0 && still_s < 0.0 && still) still_s = step.t_s;
      }
      // LOST predict_for_s after the last sighting (at most one cycle before
      // kLeavesAt), then still within the braking time from full speed.
      ASSERT_GE(lost_s, 0.0);
      ASSERT_GE(still_s, 0.0);
      EXPECT_NEAR(lost_s - kLeavesAt, config.predict_for_s, cycle_s + kEpsilon);
      EXPECT_LE(still_s - lost_s,
                config.max_linear_mps / config.max_linear_accel_mps2 + 2 * cycle_s);
      EXPECT_EQ(run.steps.back().output.state, FollowState::kLost);
      EXPECT_TRUE(EndsStill(run));
      latest_lost_s = std::max(latest_lost_s, lost_s - kLeavesAt);
      latest_still_s = std::max(latest_still_s, still_s - kLeavesAt);
    }
    const Summary s = Summarise(runs, [&](const SimRun& run) { return KeptUntil(run, kLeavesAt); });
    Print(scenario.name.c_str(), cycle_s, s);
    EXPECT_EQ(s.kept, kSeeds) << cycle_s;
    std::printf(
        "closed loop leaves    cycle %.1f s: lost at most %.1f s and still at most %.1f s "
        "after leaving\n",
        cycle_s, latest_lost_s, latest_still_s);
    ExpectWithinLimits(runs, config);
    EXPECT_LT(s.max_error_m, cycle_s < 0.3 ? 0.4 : 0.5) << cycle_s;
  }
}

TEST(ClosedLoopTest, WalkerStopsDeadAndTheRobotBrakesShort) {
  // Walking away at 0.6 m/s for 10 s, then a dead stop (no rounding): the
  // braking cap keeps the robot about min_distance_m away although the
  // filter still believes in the walk for a cycle or two.
  for (const double cycle_s : kCycles) {
    Scenario scenario;
    scenario.name = "stop-dead";
    scenario.walk = Walk(FloorPoint(1.2, 0.0), /*corner_s=*/0.0);
    scenario.walk.To(FloorPoint(7.2, 0.0), 0.6).StandFor(6.0);
    scenario.duration_s = scenario.walk.duration_s();
    scenario.cycle_s = cycle_s;
    const FollowConfig config = ConfigFor(cycle_s);
    const std::vector<SimRun> runs =
        RunSeeds(scenario, config, std::numeric_limits<double>::infinity());
    const Summary s = Summarise(runs, KeptToTheEnd);
    Print(scenario.name.c_str(), cycle_s, s);
    EXPECT_EQ(s.kept, kSeeds) << cycle_s;
    ExpectWithinLimits(runs, config);
    // The cap plans on the estimate, so noise and the filter's lag can take
    // the robot a little inside min_distance_m (measured 0.63 m at 100 ms
    // and 0.67 m at 500 ms over these seeds; 0.52 m worst over 50 seeds).
    EXPECT_GT(s.min_distance_m, config.min_distance_m - 0.1) << cycle_s;
    // The same with the cap planning to stop at 0 m instead: closer.
    FollowConfig touching = config;
    touching.min_distance_m = 0.0;
    const Summary t = Summarise(
        RunSeeds(scenario, touching, std::numeric_limits<double>::infinity()), KeptToTheEnd);
    std::printf("closed loop stop-dead cycle %.1f s: min distance %.2f m with min_distance_m = 0\n",
                cycle_s, t.min_distance_m);
    // At 100 ms the deceleration limit already brakes as hard as allowed
    // (measured 0.63 m either way); at 500 ms the cap is what keeps the
    // robot out (measured 0.67 m vs 0.54 m).
    EXPECT_LE(t.min_distance_m, s.min_distance_m + kEpsilon) << cycle_s;
    if (cycle_s > 0.3) {
      EXPECT_LT(t.min_distance_m, s.min_distance_m - 0.05);
    }
  }
}

}  // namespace
}  // namespace pmf::follow
