#include "pmf/geometry/default_profile.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

namespace pmf::geometry {
namespace {

using core::KeypointId;

constexpr double kH = kAverageAdultStatureM;

// Heights as fractions of stature (Winter fig. 4.1, after Drillis & Contini).
// MoveNet's shoulder, elbow, wrist, hip, knee and ankle points are the joint
// centres, which is what these segment ends are.
constexpr double kShoulderHeight = 0.818 * kH;                 // glenohumeral joint
constexpr double kElbowHeight = kShoulderHeight - 0.186 * kH;  // upper arm 0.186 H
constexpr double kWristHeight = kElbowHeight - 0.146 * kH;     // forearm 0.146 H
constexpr double kHipHeight = 0.530 * kH;                    // hip joint (greater trochanter level)
constexpr double kKneeHeight = 0.285 * kH;                   // thigh 0.245 H
constexpr double kAnkleHeight = kAnkleHeightOfStature * kH;  // leg 0.246 H
// Eye level midway between the vertex (1.0 H) and the chin (1.0 H minus the
// 0.130 H head height), the classical canon.
constexpr double kEyeHeight = (1.0 + (1.0 - 0.130)) / 2.0 * kH;

// Half-widths. The shoulder limb is neck (mid-shoulder point) to shoulder
// joint = half the 0.259 H biacromial width (Winter).
constexpr double kShoulderHalfWidth = 0.259 * kH / 2.0;
// Hip joint centres sit 14% of the inter-ASIS width medial of each ASIS
// (Bell, Pedersen & Brand 1990), i.e. 36% of that width either side of the
// midline; with an adult inter-ASIS width of about 0.25 m that is 0.09 m.
constexpr double kHipHalfWidth = 0.36 * 0.25;
// Knees and ankles straight under the hips (standing straight, feet apart).
constexpr double kLegHalfWidth = kHipHalfWidth;

// Head, from adult facial anthropometry (approximate means):
// interpupillary distance 63 mm (Dodgson 2004, "Variation and extrema of
// human interpupillary distance"); bitragion (ear-to-ear) breadth about
// 0.14 m; the nose tip about 4 cm below the pupils and 3 cm in front of them;
// the tragus about 2 cm below the pupils and 8 cm behind them. The ear lies
// on the standing plumb line through the shoulder joint (Kendall's posture
// line), which is the frame's forward origin.
constexpr double kEyeHalfWidth = 0.063 / 2.0;
constexpr double kEarHalfWidth = 0.14 / 2.0;
constexpr double kNoseHeight = kEyeHeight - 0.04;
constexpr double kEarHeight = kEyeHeight - 0.02;
constexpr double kEyeForward = 0.08;
constexpr double kNoseForward = kEyeForward + 0.03;

std::array<BodyPoint, core::kNumKeypoints> MakeAverageAdult() {
  std::array<BodyPoint, core::kNumKeypoints> points{};
  auto set = [&points](KeypointId id, BodyPoint point) {
    points[static_cast<std::size_t>(id)] = point;
  };
  // "left" > 0 is the person's own left side.
  set(KeypointId::kNose, {0.0, kNoseHeight, kNoseForward});
  set(KeypointId::kLeftEye, {kEyeHalfWidth, kEyeHeight, kEyeForward});
  set(KeypointId::kRightEye, {-kEyeHalfWidth, kEyeHeight, kEyeForward});
  set(KeypointId::kLeftEar, {kEarHalfWidth, kEarHeight, 0.0});
  set(KeypointId::kRightEar, {-kEarHalfWidth, kEarHeight, 0.0});
  set(KeypointId::kLeftShoulder, {kShoulderHalfWidth, kShoulderHeight, 0.0});
  set(KeypointId::kRightShoulder, {-kShoulderHalfWidth, kShoulderHeight, 0.0});
  // Arms hanging straight down from the shoulders.
  set(KeypointId::kLeftElbow, {kShoulderHalfWidth, kElbowHeight, 0.0});
  set(KeypointId::kRightElbow, {-kShoulderHalfWidth, kElbowHeight, 0.0});
  set(KeypointId::kLeftWrist, {kShoulderHalfWidth, kWristHeight, 0.0});
  set(KeypointId::kRightWrist, {-kShoulderHalfWidth, kWristHeight, 0.0});
  set(KeypointId::kLeftHip, {kHipHalfWidth, kHipHeight, 0.0});
  set(KeypointId::kRightHip, {-kHipHalfWidth, kHipHeight, 0.0});
  set(KeypointId::kLeftKnee, {kLegHalfWidth, kKneeHeight, 0.0});
  set(KeypointId::kRightKnee, {-kLegHalfWidth, kKneeHeight, 0.0});
  set(KeypointId::kLeftAnkle, {kLegHalfWidth, kAnkleHeight, 0.0});
  set(KeypointId::kRightAnkle, {-kLegHalfWidth, kAnkleHeight, 0.0});
  // MoveNet has no neck; the pose stage derives it as the mid-shoulder point.
  set(KeypointId::kNeck, {0.0, kShoulderHeight, 0.0});
  return points;
}

}  // namespace

const std::array<BodyPoint, core::kNumKeypoints>& AverageAdultKeypoints() {
  static const std::array<BodyPoint, core::kNumKeypoints> points = MakeAverageAdult();
  return points;
}

double AverageAdultLimbLengthM(Limb limb) {
  const LimbEnds ends = EndsOf(limb);
  const BodyPoint& a = AverageAdultKeypoints()[static_cast<std::size_t>(ends.from)];
  const BodyPoint& b = AverageAdultKeypoints()[static_cast<std::size_t>(ends.to)];
  return std::hypot(a.left - b.left, a.up - b.up);
}

core::Person ProjectAverageAdult(const CameraModel& camera, const BodyPlacement& placement) {
  return ProjectBody(camera, placement, AverageAdultKeypoints());
}

Body AdultOfStature(double stature_m) {
  Body body = AverageAdultKeypoints();
  const double scale = stature_m / kAverageAdultStatureM;
  for (BodyPoint& point : body) {
    point.left *= scale;
    point.up *= scale;
    point.forward *= scale;
  }
  return body;
}

core::Person ProjectBody(const CameraModel& camera, const BodyPlacement& placement,
                         const Body& body) {
  const double f = camera.FocalLengthPx();
  const double cx = camera.CentreXPx();
  const double cy = camera.CentreYPx();
  const double forward_x = std::cos(placement.theta_rad);
  const double forward_y = std::sin(placement.theta_rad);
  // The person's left is their forward turned +90 degrees.
  const double left_x = -forward_y;
  const double left_y = forward_x;
  const double cos_pitch = std::cos(camera.pitch_rad);
  const double sin_pitch = std::sin(camera.pitch_rad);
  core::Person person;
  person.score = 1.0f;
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    const BodyPoint& p = body[k];
    const double x = placement.x_m + p.forward * forward_x + p.left * left_x;
    const double y = placement.y_m + p.forward * forward_y + p.left * left_y;
    // Level camera frame (right, down, forward), then the camera pitched
    // down by pitch_rad about its x axis (camera.h).
    const double right = -y;
    const double down = camera.height_m - p.up;
    const double depth = x * cos_pitch + down * sin_pitch;
    const double image_down = down * cos_pitch - x * sin_pitch;
    if (depth <= 0.0) continue;  // behind the camera: not seen
    person.keypoints[k] = {static_cast<float>(cx + f * right / depth),
                           static_cast<float>(cy + f * image_down / depth), 1.0f};
  }
  const core::Keypoint& left = person.at(KeypointId::kLeftShoulder);
  const core::Keypoint& right = person.at(KeypointId::kRightShoulder);
  person.at(KeypointId::kNeck) = {(left.x + right.x) * 0.5f, (left.y + right.y) * 0.5f,
                                  std::min(left.score, right.score)};
  float min_x = std::numeric_limits<float>::max(), min_y = min_x;
  float max_x = std::numeric_limits<float>::lowest(), max_y = max_x;
  for (const core::Keypoint& keypoint : person.keypoints) {
    if (keypoint.score <= 0.0f) continue;
    min_x = std::min(min_x, keypoint.x);
    min_y = std::min(min_y, keypoint.y);
    max_x = std::max(max_x, keypoint.x);
    max_y = std::max(max_y, keypoint.y);
  }
  if (max_x >= min_x) person.bbox = {min_x, min_y, max_x - min_x, max_y - min_y};
  return person;
}

CalibrationProfile DefaultProfile(const CameraModel& pitched_camera) {
  if (!pitched_camera.Validate().ok()) return CalibrationProfile();
  const CameraModel camera = LevelCamera(pitched_camera);
  core::StatusOr<CalibrationProfile> profile = CalibrationProfile::Create(
      camera.image_width, camera.horizontal_fov_rad,
      std::vector<double>(kDefaultProfileDistancesM.begin(), kDefaultProfileDistancesM.end()));
  if (!profile.ok()) return CalibrationProfile();
  for (std::size_t i = 0; i < kDefaultProfileDistancesM.size(); ++i) {
    const core::Person adult =
        ProjectAverageAdult(camera, {kDefaultProfileDistancesM[i], 0.0, std::numbers::pi});
    for (Limb limb : AllLimbs()) {
      const std::optional<float> length = LimbLength(adult, limb, /*min_score=*/0.0f);
      // Cannot fail: every limb of a person in front of the camera has a positive length.
      if (length) profile->SetLength(limb, i, *length).IgnoreError();
    }
  }
  return *std::move(profile);
}

}  // namespace pmf::geometry
