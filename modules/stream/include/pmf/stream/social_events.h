// Engagement zones, waving and attention of a stream's tracked people, and
// the events their changes make: per track, the zone with hysteresis, the
// recent frames waving is judged on (geometry/engagement.h) and the recent
// attention. Lives in the stream's state, used under its lock.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/social/attention.h"
#include "pmf/social/engagement.h"

namespace pmf::stream {

struct SocialConfig {
  social::EngagementConfig zones;
  social::WavingConfig waving;
  // [ms] A tracked person's attention is that of the track's frames of this
  // long: the score their mean, attending when more than half of them were
  // (exactly half keeps the answer before). One frame's attention moves with
  // keypoint noise and a blink of a head turn; 0.5 s is 5 frames at 10 Hz, so
  // a turn to the robot shows after 3. 0 = each frame's own.
  std::int64_t attention_window_ms = 500;
  // [deg] While a track is attending, a frame whose head angles come from the
  // face mesh still counts as attending up to this far past the tolerance
  // (social.attention_tolerance_deg), as a zone is left only this much past
  // its boundary: a head held at the tolerance does not flicker in and out.
  // 5 degrees is about the spread of the mesh's angle between the frames of
  // one still head (docs/social.md).
  double looking_hysteresis_deg = 5.0;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Prefix("zone_", zones);
    f.Prefix("waving_", waving);
    f("attention_window_ms", attention_window_ms);
    f("looking_hysteresis_deg", looking_hysteresis_deg);
  }
  core::Status Validate() const;
};

enum class SocialEventKind {
  kEnteredZone,
  kLeftZone,
  kStartedWaving,
  kStoppedWaving,
  kStartedLooking,
  kStoppedLooking,
};

// A change of one tracked person's social state.
struct SocialEvent {
  SocialEventKind kind = SocialEventKind::kEnteredZone;
  std::string track_id;
  // Entered: the zone entered; left: the zone left; waving: where they are.
  int zone = 0;
  std::int64_t t_ms = 0;  // [ms] the frame's time
};

// A track's social state after one of its frames.
struct SocialCues {
  int zone = 0;  // 0 = never placed
  bool waving = false;
  // Smoothed over the track; unset when this frame has no attention.
  std::optional<social::Attention> attention;
};

class SocialEvents {
 public:
  // Updates the track seen as `person` at `t_ms` (the frame's time): the
  // zone (kept when the frame has no position), waving, and the attention
  // smoothed over the track; appends an event per change to `events`:
  // kLeftZone of the old zone before kEnteredZone of the new one,
  // kStartedWaving / kStoppedWaving, kStartedLooking / kStoppedLooking (the
  // smoothed attending changed).
  SocialCues Observe(const std::string& track_id, std::int64_t t_ms, const SocialConfig& config,
                     const pipeline::PersonAnalysis& person, std::vector<SocialEvent>* events);

  // Tracks the tracker forgot: kStoppedWaving (when waving), kStoppedLooking
  // (when attending) and kLeftZone (when placed) each, at `t_ms`.
  void ForgetGone(const std::function<bool(std::string_view)>& alive, std::int64_t t_ms,
                  std::vector<SocialEvent>* events);

  void Clear() { tracks_.clear(); }

 private:
  struct TrackState {
    int zone = 0;  // 0 = never placed
    bool waving = false;
    // Oldest first, within the waving window: about 20 at 10 Hz, so dropping
    // from the front is cheap, and IsWaving reads them in place.
    std::vector<social::ArmFrame> frames;
    // The frames' attention within attention_window_ms, oldest first.
    struct Look {
      std::int64_t t_ms;
      float score;
      bool attending;
    };
    std::vector<Look> looks;
    bool attending = false;
  };
  // Adds this frame's attention to the track's window; the window's mean
  // score, attending by majority (a tie keeps the answer before), the
  // frame's source and head angles.
  static social::Attention SmoothAttention(const social::Attention& frame, std::int64_t t_ms,
                                           const SocialConfig& config, TrackState& state);
  std::unordered_map<std::string, TrackState> tracks_;
};

// The zone of a person seen once (no track, no hysteresis); 0 without a position.
int ZoneOf(const pipeline::PersonAnalysis& person, const social::EngagementConfig& config);

}  // namespace pmf::stream
