#include "server/social_events.h"

#include <algorithm>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

void AddEvent(pmf::v1::SocialEventKind kind, const std::string& track_id, int zone,
              std::int64_t t_ms, pmf::v1::AnalyzeResponse* response) {
  pmf::v1::SocialEvent* event = response->add_events();
  event->set_kind(kind);
  event->set_track_id(track_id);
  event->set_zone(zone);
  *event->mutable_timestamp() = TimeUtil::MillisecondsToTimestamp(t_ms);
}

geometry::ArmFrame FrameOf(const pmf::v1::Person& person, std::int64_t t_ms) {
  geometry::ArmFrame frame;
  frame.t_ms = t_ms;
  const int n = std::min(person.keypoints_size(), static_cast<int>(core::kNumKeypoints));
  for (int i = 0; i < n; ++i) {
    const pmf::v1::Keypoint& k = person.keypoints(i);
    frame.body.keypoints[static_cast<std::size_t>(i)] = {k.x(), k.y(), k.score()};
  }
  // Waving needs to know a call from anything else.
  const auto call = [](int gesture) {
    return gesture == pmf::v1::GESTURE_CALL ? geometry::Gesture::kCall
                                            : geometry::Gesture::kUndefined;
  };
  frame.gestures = {call(person.left_arm()), call(person.right_arm())};
  return frame;
}

// [ms] Longer would answer "is she looking at me" with what she did seconds ago.
constexpr std::int64_t kMaxAttentionWindowMs = 10'000;

}  // namespace

core::Status SocialConfig::Validate() const {
  if (const core::Status status = zones.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("social: ", status.message()));
  }
  if (const core::Status status = waving.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("social: ", status.message()));
  }
  if (attention_window_ms < 0 || attention_window_ms > kMaxAttentionWindowMs) {
    return absl::InvalidArgumentError(absl::StrCat("social.attention_window_ms must be in [0, ",
                                                   kMaxAttentionWindowMs, "], got ",
                                                   attention_window_ms));
  }
  return absl::OkStatus();
}

int ZoneOf(const pmf::v1::Person& person, const geometry::EngagementConfig& config) {
  if (!person.has_position() || !(person.position().distance() > 0.0)) return 0;
  return geometry::EngagementZone(person.position().distance(), person.position().bearing(),
                                  /*previous=*/0, config);
}

void SocialEvents::Observe(const std::string& track_id, std::int64_t t_ms,
                           const SocialConfig& config, pmf::v1::Person* person,
                           pmf::v1::AnalyzeResponse* response) {
  TrackState& state = tracks_[track_id];
  if (person->has_position() && person->position().distance() > 0.0) {
    const int zone = geometry::EngagementZone(
        person->position().distance(), person->position().bearing(), state.zone, config.zones);
    if (zone != state.zone) {
      if (state.zone != 0) {
        AddEvent(pmf::v1::SOCIAL_EVENT_LEFT_ZONE, track_id, state.zone, t_ms, response);
      }
      AddEvent(pmf::v1::SOCIAL_EVENT_ENTERED_ZONE, track_id, zone, t_ms, response);
      state.zone = zone;
    }
  }
  person->set_zone(state.zone);

  state.frames.push_back(FrameOf(*person, t_ms));
  std::erase_if(state.frames, [&](const geometry::ArmFrame& frame) {
    return frame.t_ms < t_ms - config.waving.window_ms;
  });
  const bool waving = geometry::IsWaving(state.frames, config.waving);
  if (waving != state.waving) {
    AddEvent(waving ? pmf::v1::SOCIAL_EVENT_STARTED_WAVING : pmf::v1::SOCIAL_EVENT_STOPPED_WAVING,
             track_id, state.zone, t_ms, response);
    state.waving = waving;
  }
  person->set_waving(waving);

  if (person->has_attention()) {
    state.looks.push_back({t_ms, person->attention().score(), person->attention().attending()});
    // The window (t - window, t]: 5 frames of 0.5 s at 10 Hz; 0 keeps this frame's alone.
    const std::int64_t window_ms = std::max<std::int64_t>(config.attention_window_ms, 1);
    std::erase_if(state.looks,
                  [&](const TrackState::Look& look) { return t_ms - look.t_ms >= window_ms; });
    double score_sum = 0.0;
    std::size_t attending = 0;
    for (const TrackState::Look& look : state.looks) {
      score_sum += look.score;
      attending += look.attending ? 1 : 0;
    }
    if (2 * attending != state.looks.size()) state.attending = 2 * attending > state.looks.size();
    person->mutable_attention()->set_score(
        static_cast<float>(score_sum / static_cast<double>(state.looks.size())));
    person->mutable_attention()->set_attending(state.attending);
  }
}

void SocialEvents::ForgetGone(const std::function<bool(std::string_view)>& alive, std::int64_t t_ms,
                              pmf::v1::AnalyzeResponse* response) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (alive(it->first)) {
      ++it;
      continue;
    }
    if (it->second.waving) {
      AddEvent(pmf::v1::SOCIAL_EVENT_STOPPED_WAVING, it->first, it->second.zone, t_ms, response);
    }
    if (it->second.zone != 0) {
      AddEvent(pmf::v1::SOCIAL_EVENT_LEFT_ZONE, it->first, it->second.zone, t_ms, response);
    }
    it = tracks_.erase(it);
  }
}

}  // namespace pmf::server
