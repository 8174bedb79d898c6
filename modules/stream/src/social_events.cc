#include "pmf/stream/social_events.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace pmf::stream {
namespace {

social::ArmFrame FrameOf(const pipeline::PersonAnalysis& person, std::int64_t t_ms) {
  social::ArmFrame frame;
  frame.t_ms = t_ms;
  frame.body.keypoints = person.body.keypoints;
  // Waving needs to know a call from anything else.
  const auto call = [](geometry::Gesture gesture) {
    return gesture == geometry::Gesture::kCall ? geometry::Gesture::kCall
                                               : geometry::Gesture::kUndefined;
  };
  if (person.arms) frame.gestures = {call(person.arms->left_arm), call(person.arms->right_arm)};
  return frame;
}

bool Placed(const pipeline::PersonAnalysis& person) {
  return person.position && person.position->distance > 0.0;
}

// [ms] Longer would answer "is she looking at me" with what she did seconds ago.
constexpr std::int64_t kMaxAttentionWindowMs = 10'000;
// [deg] More would keep a head turned well away "looking".
constexpr double kMaxLookingHysteresisDeg = 30.0;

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
  if (!(looking_hysteresis_deg >= 0.0 && looking_hysteresis_deg <= kMaxLookingHysteresisDeg)) {
    return absl::InvalidArgumentError(absl::StrCat("social.looking_hysteresis_deg must be in [0, ",
                                                   kMaxLookingHysteresisDeg, "]"));
  }
  return absl::OkStatus();
}

int ZoneOf(const pipeline::PersonAnalysis& person, const social::EngagementConfig& config) {
  if (!Placed(person)) return 0;
  return social::EngagementZone(person.position->distance, person.position->bearing,
                                /*previous=*/0, config);
}

SocialCues SocialEvents::Observe(const std::string& track_id, std::int64_t t_ms,
                                 const SocialConfig& config, const pipeline::PersonAnalysis& person,
                                 std::vector<SocialEvent>* events) {
  TrackState& state = tracks_[track_id];
  if (Placed(person)) {
    const int zone = social::EngagementZone(person.position->distance, person.position->bearing,
                                            state.zone, config.zones);
    if (zone != state.zone) {
      if (state.zone != 0) {
        events->push_back({SocialEventKind::kLeftZone, track_id, state.zone, t_ms});
      }
      events->push_back({SocialEventKind::kEnteredZone, track_id, zone, t_ms});
      state.zone = zone;
    }
  }

  state.frames.push_back(FrameOf(person, t_ms));
  std::erase_if(state.frames, [&](const social::ArmFrame& frame) {
    return frame.t_ms < t_ms - config.waving.window_ms;
  });
  const bool waving = social::IsWaving(state.frames, config.waving);
  if (waving != state.waving) {
    events->push_back({waving ? SocialEventKind::kStartedWaving : SocialEventKind::kStoppedWaving,
                       track_id, state.zone, t_ms});
    state.waving = waving;
  }

  SocialCues cues;
  cues.zone = state.zone;
  cues.waving = waving;
  if (person.attention) {
    const bool was_attending = state.attending;
    cues.attention = SmoothAttention(*person.attention, t_ms, config, state);
    if (state.attending != was_attending) {
      events->push_back(
          {state.attending ? SocialEventKind::kStartedLooking : SocialEventKind::kStoppedLooking,
           track_id, state.zone, t_ms});
    }
  }
  return cues;
}

social::Attention SocialEvents::SmoothAttention(const social::Attention& frame, std::int64_t t_ms,
                                                const SocialConfig& config, TrackState& state) {
  // The score kept at the precision a frame reports it (Attention.score is a
  // float), so the mean is that of the scores the frames showed.
  // Hysteresis: while the track attends, a mesh frame a little past the
  // tolerance still counts as attending.
  bool frame_attending = frame.attending;
  if (frame.head && state.attending) {
    frame_attending =
        frame.head->off_camera_deg <= frame.tolerance_deg + config.looking_hysteresis_deg;
  }
  state.looks.push_back({t_ms, static_cast<float>(frame.score), frame_attending});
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
  social::Attention smoothed = frame;
  smoothed.score = score_sum / static_cast<double>(state.looks.size());
  smoothed.attending = state.attending;
  return smoothed;
}

void SocialEvents::ForgetGone(const std::function<bool(std::string_view)>& alive, std::int64_t t_ms,
                              std::vector<SocialEvent>* events) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (alive(it->first)) {
      ++it;
      continue;
    }
    if (it->second.waving) {
      events->push_back({SocialEventKind::kStoppedWaving, it->first, it->second.zone, t_ms});
    }
    if (it->second.attending) {
      events->push_back({SocialEventKind::kStoppedLooking, it->first, it->second.zone, t_ms});
    }
    if (it->second.zone != 0) {
      events->push_back({SocialEventKind::kLeftZone, it->first, it->second.zone, t_ms});
    }
    it = tracks_.erase(it);
  }
}

}  // namespace pmf::stream
