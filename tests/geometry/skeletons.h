// Hand-built skeletons for the posture and gesture tests: an average adult
// from segment proportions of stature H (Winter's table, the numbers posture.cc
// cites), placed in image pixels (y down). Every keypoint is set with score
// 0.9 unless a test hides it.
#pragma once

#include <cmath>
#include <numbers>

#include "pmf/core/person.h"

namespace pmf::geometry::testing {

using core::KeypointId;

inline void Set(core::Person& p, KeypointId id, double x, double y, float score = 0.9f) {
  p.at(id) = {static_cast<float>(x), static_cast<float>(y), score};
}

inline void Hide(core::Person& p, KeypointId id) { p.at(id).score = 0.0f; }

inline void SetNeck(core::Person& p) {
  const auto& l = p.at(KeypointId::kLeftShoulder);
  const auto& r = p.at(KeypointId::kRightShoulder);
  p.at(KeypointId::kNeck) = {(l.x + r.x) / 2, (l.y + r.y) / 2, std::min(l.score, r.score)};
}

// Facing the camera: the person's right side is on image left. `cx` is the
// body's centre column, `top` the top of the head, `h` the stature [px].
inline core::Person StandingFacingCamera(double cx = 320, double top = 40, double h = 400) {
  core::Person p;
  auto at = [&](KeypointId id, double dx, double fy) { Set(p, id, cx + dx * h, top + fy * h); };
  at(KeypointId::kNose, 0.0, 0.07);
  at(KeypointId::kRightEye, -0.03, 0.055);
  at(KeypointId::kLeftEye, 0.03, 0.055);
  at(KeypointId::kRightEar, -0.06, 0.065);
  at(KeypointId::kLeftEar, 0.06, 0.065);
  at(KeypointId::kRightShoulder, -0.13, 0.18);
  at(KeypointId::kLeftShoulder, 0.13, 0.18);
  at(KeypointId::kRightElbow, -0.15, 0.365);
  at(KeypointId::kLeftElbow, 0.15, 0.365);
  at(KeypointId::kRightWrist, -0.16, 0.51);
  at(KeypointId::kLeftWrist, 0.16, 0.51);
  at(KeypointId::kRightHip, -0.095, 0.47);
  at(KeypointId::kLeftHip, 0.095, 0.47);
  at(KeypointId::kRightKnee, -0.09, 0.715);
  at(KeypointId::kLeftKnee, 0.09, 0.715);
  at(KeypointId::kRightAnkle, -0.09, 0.96);
  at(KeypointId::kLeftAnkle, 0.09, 0.96);
  SetNeck(p);
  p.score = 0.9f;
  return p;
}

// Seen from behind: the person's left side is on image left.
inline core::Person StandingBackToCamera(double cx = 320, double top = 40, double h = 400) {
  core::Person p = StandingFacingCamera(cx, top, h);
  auto mirror = [&](KeypointId a, KeypointId b) { std::swap(p.at(a).x, p.at(b).x); };
  mirror(KeypointId::kLeftShoulder, KeypointId::kRightShoulder);
  mirror(KeypointId::kLeftElbow, KeypointId::kRightElbow);
  mirror(KeypointId::kLeftWrist, KeypointId::kRightWrist);
  mirror(KeypointId::kLeftHip, KeypointId::kRightHip);
  mirror(KeypointId::kLeftKnee, KeypointId::kRightKnee);
  mirror(KeypointId::kLeftAnkle, KeypointId::kRightAnkle);
  mirror(KeypointId::kLeftEye, KeypointId::kRightEye);
  mirror(KeypointId::kLeftEar, KeypointId::kRightEar);
  Hide(p, KeypointId::kNose);
  Hide(p, KeypointId::kLeftEye);
  Hide(p, KeypointId::kRightEye);
  return p;
}

// Every keypoint turned by `angle_rad` about (cx, cy) (image frame, y down).
inline core::Person Rotated(core::Person p, double angle_rad, double cx, double cy) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  for (auto& k : p.keypoints) {
    const double x = k.x - cx;
    const double y = k.y - cy;
    k.x = static_cast<float>(cx + c * x - s * y);
    k.y = static_cast<float>(cy + s * x + c * y);
  }
  return p;
}

}  // namespace pmf::geometry::testing
