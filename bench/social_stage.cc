#include "social_stage.h"

#include <algorithm>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "pmf/geometry/camera.h"
#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/gesture.h"
#include "pmf/stream/social_events.h"

namespace pmf::bench {
namespace {

constexpr std::int64_t kFrameMs = 100;  // 10 Hz
constexpr int kWarmUpFrames = 30;       // 3 s: the 2 s waving window is full

// The average adult `distance_m` ahead, facing the camera, the right hand
// held up (elbow out at shoulder height, forearm upright) or down.
pipeline::PersonAnalysis Person(double distance_m, bool hand_up) {
  geometry::Body body = geometry::AverageAdultKeypoints();
  if (hand_up) {
    auto at = [&body](core::KeypointId id) -> geometry::BodyPoint& {
      return body[static_cast<std::size_t>(id)];
    };
    const geometry::BodyPoint shoulder = at(core::KeypointId::kRightShoulder);
    at(core::KeypointId::kRightElbow) = {shoulder.left - 0.2, shoulder.up, 0.0};
    at(core::KeypointId::kRightWrist) = {shoulder.left - 0.2, shoulder.up + 0.25, 0.0};
  }
  const geometry::CameraModel pepper{640, 480,
                                     geometry::DegToRad(geometry::kPepperHorizontalFovDeg),
                                     geometry::kPepperCameraHeightM};
  pipeline::PersonAnalysis person;
  person.body = geometry::ProjectBody(pepper, {distance_m, 0.0, std::numbers::pi}, body);
  person.arms = geometry::ClassifyGestures(person.body, geometry::GestureConfig{});
  person.position.emplace();
  person.position->x = distance_m;
  person.position->distance = distance_m;
  person.attention = social::Attention{.score = 0.9, .attending = true};
  return person;
}

}  // namespace

Summary TimeSocialEvents(int people, int runs) {
  stream::SocialEvents social;
  const stream::SocialConfig config;
  std::vector<pipeline::PersonAnalysis> seen;
  std::vector<std::string> ids;
  for (int i = 0; i < people; ++i) {
    seen.push_back(Person(1.0 + 2.0 * i / std::max(people - 1, 1), i % 2 == 0));
    ids.push_back("track-" + std::to_string(i));
  }
  std::vector<double> per_person_ms;
  for (int frame = 0; frame < kWarmUpFrames + runs; ++frame) {
    std::vector<stream::SocialEvent> events;
    events.reserve(static_cast<std::size_t>(people));  // allocated outside the timing
    const std::int64_t t_ms = frame * kFrameMs;
    const double ms = Time([&] {
      for (int i = 0; i < people; ++i) {
        social.Observe(ids[static_cast<std::size_t>(i)], t_ms, config,
                       seen[static_cast<std::size_t>(i)], &events);
      }
    });
    if (frame >= kWarmUpFrames) per_person_ms.push_back(ms / people);
  }
  return Summarise(per_person_ms);
}

}  // namespace pmf::bench
