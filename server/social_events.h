// Engagement zones and waving of a stream's tracked people, and the events
// their changes make (AnalyzeResponse.events): per track, the zone with
// hysteresis and the recent frames waving is judged on (geometry/
// engagement.h). Lives in the stream's state, used under its lock.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "pmf/geometry/engagement.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

struct SocialConfig {
  geometry::EngagementConfig zones;
  geometry::WavingConfig waving;
  // [ms] A tracked person's attention is that of the track's frames of this
  // long: the score their mean, attending when more than half of them were
  // (exactly half keeps the answer before). One frame's attention moves with
  // keypoint noise and a blink of a head turn; 0.5 s is 5 frames at 10 Hz, so
  // a turn to the robot shows after 3. 0 = each frame's own.
  std::int64_t attention_window_ms = 500;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Prefix("zone_", zones);
    f.Prefix("waving_", waving);
    f("attention_window_ms", attention_window_ms);
  }
  core::Status Validate() const;
};

class SocialEvents {
 public:
  // Updates the track seen as `person` at `t_ms` (the frame's time): sets
  // person->zone (kept when the frame has no position) and person->waving,
  // smooths person->attention over the track (left unset when this frame has
  // none), and appends an event per change: LEFT_ZONE of the old zone before
  // ENTERED_ZONE of the new one, STARTED / STOPPED_WAVING.
  void Observe(const std::string& track_id, std::int64_t t_ms, const SocialConfig& config,
               pmf::v1::Person* person, pmf::v1::AnalyzeResponse* response);

  // Tracks the tracker forgot: LEFT_ZONE (and STOPPED_WAVING) each, at `t_ms`.
  void ForgetGone(const std::function<bool(std::string_view)>& alive, std::int64_t t_ms,
                  pmf::v1::AnalyzeResponse* response);

  void Clear() { tracks_.clear(); }

 private:
  struct TrackState {
    int zone = 0;  // 0 = never placed
    bool waving = false;
    // Oldest first, within the waving window: about 20 at 10 Hz, so dropping
    // from the front is cheap, and IsWaving reads them in place.
    std::vector<geometry::ArmFrame> frames;
    // The frames' attention within attention_window_ms, oldest first.
    struct Look {
      std::int64_t t_ms;
      float score;
      bool attending;
    };
    std::vector<Look> looks;
    bool attending = false;
  };
  std::unordered_map<std::string, TrackState> tracks_;
};

// The zone of a person seen once (no track, no hysteresis); 0 without a position.
int ZoneOf(const pmf::v1::Person& person, const geometry::EngagementConfig& config);

}  // namespace pmf::server
