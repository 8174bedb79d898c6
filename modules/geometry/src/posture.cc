#include "pmf/geometry/posture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

namespace pmf::geometry {
namespace {

using core::KeypointId;

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double Norm(Vec2 a) { return std::hypot(a.x, a.y); }

// [rad] angle at b between b->a and b->c.
double AngleAt(Vec2 a, Vec2 b, Vec2 c) {
  const Vec2 u = a - b;
  const Vec2 v = c - b;
  const double denom = Norm(u) * Norm(v);
  if (denom <= 0.0) return std::numbers::pi;
  return std::acos(std::clamp(Dot(u, v) / denom, -1.0, 1.0));
}

// 0 at `from`, 1 at `to`, linear between, clamped; works for from > to too.
double Ramp(double value, double from, double to) {
  return std::clamp((value - from) / (to - from), 0.0, 1.0);
}

constexpr double Deg(double degrees) { return degrees * std::numbers::pi / 180.0; }

struct Side {
  KeypointId hip, knee, ankle, shoulder;
};
constexpr std::array<Side, 2> kSides = {{
    {KeypointId::kLeftHip, KeypointId::kLeftKnee, KeypointId::kLeftAnkle,
     KeypointId::kLeftShoulder},
    {KeypointId::kRightHip, KeypointId::kRightKnee, KeypointId::kRightAnkle,
     KeypointId::kRightShoulder},
}};

// Keypoint access with the two levels of belief the rules need.
class Skeleton {
 public:
  Skeleton(const core::Person& person, int image_height, const PostureConfig& config)
      : person_(person),
        min_score_(config.min_keypoint_score),
        edge_y_(image_height * (1.0 - config.edge_margin)),
        trusted_edge_score_(config.trusted_edge_score),
        full_evidence_score_(std::max(config.full_evidence_score, 1e-3f)) {}

  // Above the score threshold and at a finite place (a misbehaving network's
  // NaN must not turn into a confident class).
  bool Has(KeypointId id) const {
    return Visible(person_, id, min_score_) && std::isfinite(person_.at(id).x) &&
           std::isfinite(person_.at(id).y);
  }
  // Visible, and not a low-score guess on the bottom border (PostureConfig::edge_margin).
  bool Trusted(KeypointId id) const {
    return Has(id) && (person_.at(id).y < edge_y_ || person_.at(id).score >= trusted_edge_score_);
  }
  Vec2 At(KeypointId id) const { return {person_.at(id).x, person_.at(id).y}; }
  // [0, 1] how much a cue resting on this keypoint counts.
  double Evidence(KeypointId id) const {
    return std::min(1.0, static_cast<double>(person_.at(id).score / full_evidence_score_));
  }

  // Mid-hip of the trusted hips.
  std::optional<Vec2> Hips() const {
    const bool left = Trusted(KeypointId::kLeftHip);
    const bool right = Trusted(KeypointId::kRightHip);
    if (left && right) {
      const Vec2 l = At(KeypointId::kLeftHip);
      const Vec2 r = At(KeypointId::kRightHip);
      return Vec2{(l.x + r.x) / 2, (l.y + r.y) / 2};
    }
    if (left) return At(KeypointId::kLeftHip);
    if (right) return At(KeypointId::kRightHip);
    return std::nullopt;
  }

 private:
  const core::Person& person_;
  float min_score_;
  double edge_y_;  // [px] below this row a low-score keypoint is a guess
  float trusted_edge_score_;
  float full_evidence_score_;
};

// One leg, measured along the torso's own downward axis in torso lengths, so
// the cues do not depend on the distance and a whole-body tilt changes only
// the lying cue. Weights in [0, 1] scale each cue by the confidence of the
// keypoints it rests on (PostureConfig::full_evidence_score).
struct LegMeasure {
  double thigh_drop = 0.0;  // hip to knee extent down the torso axis
  double thigh_weight = 0.0;
  std::optional<double> leg_drop;    // hip to ankle extent down the torso axis
  std::optional<double> knee_angle;  // [rad] pi = straight
  double leg_weight = 0.0;
};

// What the rules look at, from trusted keypoints only (Skeleton::Trusted: a
// guessed knee on the border says nothing either way).
struct BodyMeasures {
  double torso_length = 0.0;        // [px] neck to mid-hip
  double torso_tilt = 0.0;          // [rad] torso axis from the image vertical
  double torso_over_width = 0.0;    // torso length / shoulder width; 0 = unknown
  std::vector<LegMeasure> legs;     // visible legs, 0..2
  int horizontal_leg_segments = 0;  // thighs and calves with |dx| > 2|dy|
};

// A calf counts only when the ankle is below the knee along the torso by this
// share of the torso (a calf is ~0.85 torso long), or the calf is horizontal:
// an ankle level with or above its knee is, on these photos, a misplaced guess.
constexpr double kMinCalfDrop = 0.3;

void MeasureLeg(const Skeleton& body, const Side& side, Vec2 axis, BodyMeasures& m) {
  if (!body.Trusted(side.hip) || !body.Trusted(side.knee)) return;
  const Vec2 hip = body.At(side.hip);
  const Vec2 knee = body.At(side.knee);
  const Vec2 thigh = knee - hip;
  LegMeasure leg;
  leg.thigh_drop = Dot(thigh, axis) / m.torso_length;
  leg.thigh_weight = std::min(body.Evidence(side.hip), body.Evidence(side.knee));
  if (std::abs(thigh.x) > 2 * std::abs(thigh.y)) ++m.horizontal_leg_segments;
  if (body.Trusted(side.ankle)) {
    const Vec2 ankle = body.At(side.ankle);
    const Vec2 calf = ankle - knee;
    const bool horizontal_calf = std::abs(calf.x) > 2 * std::abs(calf.y);
    if (Dot(calf, axis) / m.torso_length >= kMinCalfDrop || horizontal_calf) {
      if (horizontal_calf) ++m.horizontal_leg_segments;
      leg.leg_drop = Dot(ankle - hip, axis) / m.torso_length;
      leg.knee_angle = AngleAt(hip, knee, ankle);
      leg.leg_weight = std::min(leg.thigh_weight, body.Evidence(side.ankle));
    }
  }
  m.legs.push_back(leg);
}

std::optional<BodyMeasures> Measure(const Skeleton& body) {
  const auto hips = body.Hips();
  if (!body.Has(KeypointId::kNeck) || !hips) return std::nullopt;
  const Vec2 neck = body.At(KeypointId::kNeck);
  const Vec2 down = *hips - neck;
  BodyMeasures m;
  m.torso_length = Norm(down);
  if (m.torso_length < 1.0) return std::nullopt;
  const Vec2 axis{down.x / m.torso_length, down.y / m.torso_length};
  m.torso_tilt = std::acos(std::clamp(axis.y, -1.0, 1.0));
  if (body.Has(KeypointId::kLeftShoulder) && body.Has(KeypointId::kRightShoulder)) {
    const double width =
        Norm(body.At(KeypointId::kLeftShoulder) - body.At(KeypointId::kRightShoulder));
    if (width > 1.0) m.torso_over_width = m.torso_length / width;
  }
  for (const Side& side : kSides) MeasureLeg(body, side, axis, m);
  return m;
}

// Standing: an upright torso over long legs that continue the torso line.
// Sitting: an upright torso over legs that are short along it (thighs
// horizontal or pointing at the camera, feet near knee level) or sharply bent
// (crouching counts as sitting: the body is lowered on bent knees).
// Lying: a torso far from vertical (across the camera axis) or strongly
// foreshortened against the shoulder width (along the camera axis).
//
// Proportions of an average adult (Winter, Biomechanics and Motor Control of
// Human Movement, segment lengths as fractions of stature H): shoulder-to-hip
// 0.29 H, thigh 0.245 H, calf 0.246 H, biacromial width 0.26 H. So standing
// facing the camera: thigh drop ~0.85 torso, hip-to-ankle drop ~1.7 torso,
// torso / shoulder-keypoint width ~1.3. Sitting on a chair: thigh drop near 0,
// hip-to-ankle drop ~ one calf ~0.85-1.0 torso. The ramps below sit between those
// values with room for MoveNet's noise and for poses in between. Each cue
// takes its strongest leg: one long straight leg is enough to stand on (a
// walker's other knee is bent), one thigh on the seat is enough to sit.
PostureScores ScoreMeasures(const BodyMeasures& m) {
  PostureScores s;
  // Lying across the camera axis: the torso turns from vertical to horizontal.
  const double across = Ramp(m.torso_tilt, Deg(40), Deg(65));
  // Lying along the camera axis: a standing camera sees a lying torso
  // shortened to well below the shoulder width (~0.4 at 3 m from 1.1 m up).
  const double along = m.torso_over_width > 0.0 ? Ramp(m.torso_over_width, 0.8, 0.5) : 0.0;
  s.lying = 3.0 * std::max(across, along);
  // Horizontal leg segments add to lying only when the torso is not upright:
  // a sitting person's thighs are horizontal too (original: +0.5 / +1 each).
  s.lying += across * 0.5 * m.horizontal_leg_segments;

  double long_thigh = 0, short_thigh = 0, long_leg = 0, short_leg = 0, straight = 0, bent = 0;
  for (const LegMeasure& leg : m.legs) {
    long_thigh = std::max(long_thigh, leg.thigh_weight * Ramp(leg.thigh_drop, 0.40, 0.60));
    short_thigh = std::max(short_thigh, leg.thigh_weight * Ramp(leg.thigh_drop, 0.50, 0.30));
    if (!leg.leg_drop) continue;
    long_leg = std::max(long_leg, leg.leg_weight * Ramp(*leg.leg_drop, 1.1, 1.4));
    short_leg = std::max(short_leg, leg.leg_weight * Ramp(*leg.leg_drop, 1.25, 0.95));
    // Original: +1 standing when the knee angle > 2.9 rad; MoveNet's knees are
    // noisier than OpenPose's, so 2.8 rad (160 deg). A thigh pointing at the
    // camera looks straight in the image whatever the knee does, so the cue
    // needs a thigh seen at length. Original sitting: +(2.7 - angle) below
    // 2.7 rad; kept.
    if (*leg.knee_angle > 2.8) {
      straight = std::max(straight, leg.leg_weight * Ramp(leg.thigh_drop, 0.40, 0.60));
    }
    bent = std::max(bent, leg.leg_weight * std::max(0.0, 2.7 - *leg.knee_angle));
  }
  // Standing and sitting read the legs along the torso, so they are only
  // meaningful while the torso is seen upright and at its true length.
  const double upright = (1.0 - across) * (1.0 - along);
  s.standing = upright * (2.0 * long_thigh + 2.0 * long_leg + straight);
  s.sitting = upright * (2.0 * short_thigh + 2.0 * short_leg + bent);
  return s;
}

// Without hips the torso is unknown; a head beside horizontal shoulders' line
// is the one lying cue left (head and shoulders side by side in the image).
PostureScores ScoreUpperBodyOnly(const Skeleton& body) {
  PostureScores s;
  if (!body.Has(KeypointId::kNeck) || !body.Has(KeypointId::kNose)) return s;
  const Vec2 up = body.At(KeypointId::kNose) - body.At(KeypointId::kNeck);
  const double tilt = std::atan2(std::abs(up.x), -up.y);  // 0 = head straight above the neck
  s.lying = 3.0 * Ramp(tilt, Deg(50), Deg(75));
  return s;
}

Posture Decide(const PostureScores& s, double min_score, double min_margin) {
  const std::array<std::pair<double, Posture>, 3> ranked_input = {{
      {s.standing, Posture::kStanding},
      {s.sitting, Posture::kSitting},
      {s.lying, Posture::kLying},
  }};
  auto ranked = ranked_input;
  std::sort(ranked.begin(), ranked.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  // Written so that NaN scores fail, and a tie is undefined even with min_margin = 0.
  const double gap = ranked[0].first - ranked[1].first;
  if (!(ranked[0].first >= min_score) || !(gap >= min_margin) || !(gap > 0.0)) {
    return Posture::kUndefined;
  }
  return ranked[0].second;
}

}  // namespace

std::string_view PostureName(Posture posture) {
  switch (posture) {
    case Posture::kStanding:
      return "standing";
    case Posture::kSitting:
      return "sitting";
    case Posture::kLying:
      return "lying";
    case Posture::kUndefined:
      break;
  }
  return "undefined";
}

core::Status PostureConfig::Validate() const {
  if (!(min_keypoint_score >= 0.0f && min_keypoint_score < 1.0f)) {
    return absl::InvalidArgumentError("posture.min_keypoint_score must be in [0, 1)");
  }
  if (!(edge_margin >= 0.0 && edge_margin < 0.5)) {
    return absl::InvalidArgumentError("posture.edge_margin must be in [0, 0.5)");
  }
  if (!(min_score >= 0.0) || !(min_margin >= 0.0)) {
    return absl::InvalidArgumentError("posture.min_score and posture.min_margin must be >= 0");
  }
  return absl::OkStatus();
}

PostureResult ClassifyPosture(const core::Person& person, int image_height,
                              const PostureConfig& config) {
  const Skeleton body(person, image_height, config);
  PostureResult result;
  if (const auto measures = Measure(body)) {
    result.scores = ScoreMeasures(*measures);
  } else {
    result.scores = ScoreUpperBodyOnly(body);
  }
  result.posture = Decide(result.scores, config.min_score, config.min_margin);
  return result;
}

PostureResult OriginalPosture(const core::Person& person, int image_height,
                              float min_keypoint_score) {
  PostureConfig original;
  original.min_keypoint_score = min_keypoint_score;
  original.edge_margin = 0.0;  // the original trusted every keypoint
  const Skeleton body(person, image_height, original);
  PostureScores s;
  for (const Side& side : kSides) {
    if (!body.Has(side.hip) || !body.Has(side.knee)) continue;
    const Vec2 thigh = body.At(side.knee) - body.At(side.hip);
    s.standing += std::abs(thigh.y) > 2 * std::abs(thigh.x) ? 0.5 : -0.5;
    if (std::abs(thigh.x) > 2 * std::abs(thigh.y)) s.lying += 0.5;
    if (!body.Has(side.ankle)) continue;
    const Vec2 calf = body.At(side.ankle) - body.At(side.knee);
    const double knee = AngleAt(body.At(side.hip), body.At(side.knee), body.At(side.ankle));
    if (knee > 2.9) s.standing += 1.0;
    s.sitting += std::abs(calf.y) > std::abs(thigh.y) ? 1.0 : -0.5;
    if (knee < 2.7) s.sitting += 2.7 - knee;
    if (std::abs(calf.x) > 2 * std::abs(calf.y)) s.lying += 1.0;
  }
  if (body.Has(KeypointId::kNeck) && body.At(KeypointId::kNeck).y < image_height / 3.0) {
    s.standing += 4.0;
  }
  constexpr std::array<KeypointId, 5> kHead = {KeypointId::kNose, KeypointId::kLeftEye,
                                               KeypointId::kRightEye, KeypointId::kLeftEar,
                                               KeypointId::kRightEar};
  for (KeypointId id : kHead) {
    if (body.Has(id) && body.At(id).y > image_height * 2.0 / 3.0) {
      s.lying += 6.0;
      break;
    }
  }
  PostureResult result;
  result.scores = s;
  // Highest wins, ties (including all zero) -> undefined.
  result.posture = Decide(s, /*min_score=*/-1e9, /*min_margin=*/1e-9);
  return result;
}

}  // namespace pmf::geometry
