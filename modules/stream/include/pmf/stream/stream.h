// One camera stream: its people tracker, the social cues of its tracks, the
// latest description of every track, and the pipeline's memory of its
// previous frame. Not thread-safe: Streams (streams.h) hands it out under
// its lock.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/social/engagement.h"
#include "pmf/stream/person_queries.h"
#include "pmf/stream/social_events.h"
#include "pmf/stream/tracked_person.h"
#include "pmf/tracking/tracker.h"

namespace pmf::stream {

// One frame through the stream.
struct TrackedFrame {
  std::vector<TrackedPerson> people;  // the frame's people, in the analysis's order
  std::vector<SocialEvent> events;    // in the order they happened
};

class Stream {
 public:
  Stream(std::string id, const tracking::TrackerConfig& tracker, const pipeline::ReuseConfig& reuse,
         const SocialConfig& social);

  // The people of the frame at `t_ms` (the frame's time) through the
  // tracker: each gets its track's id, score and median height; with
  // `social`, the track's zone, waving and smoothed attention and the events
  // of their changes (also of the tracks the tracker forgot meanwhile). The
  // latest description of every track is kept; forgotten tracks' are dropped.
  TrackedFrame Track(std::vector<pipeline::PersonAnalysis> people, std::int64_t t_ms, bool social);

  // Live tracks, most recently seen first.
  std::vector<const tracking::Track*> Tracks() const { return tracker_.Tracks(); }
  // INVALID_ARGUMENT for an empty id, NOT_FOUND naming the track and the stream.
  core::StatusOr<const tracking::Track*> FindTrack(std::string_view track_id) const;
  // The track as its last frame showed it; null when never described.
  const TrackedPerson* LastSeenAs(std::string_view track_id) const;
  // Live tracks whose latest description matches, most recently seen first.
  std::vector<const tracking::Track*> Find(const PersonQuery& query) const;
  // forget(T) of eq. 4 at the track's last sighting.
  double ForgetScoreOf(const tracking::Track& track) const;
  bool SetRole(std::string_view track_id, tracking::Role role);  // false for an unknown id
  // Forgets every track, its description and social state; returns how many.
  int Reset();
  // One more frame analysed on this stream at `server_now_ms` (the server's
  // clock, what ListStreams shows); returns its 1-based number. Reset keeps
  // the count: it empties the tracker, the stream goes on.
  std::int64_t CountFrame(std::int64_t server_now_ms);
  std::int64_t frames() const { return frames_; }
  std::int64_t last_frame_ms() const { return last_frame_ms_; }  // [ms] server clock; 0 = none

  const std::string& id() const { return id_; }
  // The pipeline reads and writes it outside the stream's lock (it has its
  // own): shared, so a stream dropped meanwhile does not pull it away.
  const std::shared_ptr<pipeline::StreamMemory>& memory() const { return memory_; }

 private:
  // Forgotten tracks take their description and social state with them.
  void ForgetGone(std::int64_t t_ms, std::vector<SocialEvent>* events);

  std::string id_;
  tracking::Tracker tracker_;
  SocialConfig social_config_;
  SocialEvents social_;
  std::map<std::string, TrackedPerson, std::less<>> last_seen_as_;  // by track id
  std::shared_ptr<pipeline::StreamMemory> memory_;
  std::int64_t frames_ = 0;
  std::int64_t last_frame_ms_ = 0;  // [ms] server clock
};

// The people of a frame nobody tracks (no stream, or tracking not asked):
// their own height and attention; with `social`, the zone of one sighting.
std::vector<TrackedPerson> UntrackedPeople(std::vector<pipeline::PersonAnalysis> people,
                                           bool social, const social::EngagementConfig& zones);

}  // namespace pmf::stream
