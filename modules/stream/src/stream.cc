#include "pmf/stream/stream.h"

#include <unordered_set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "pmf/stream/observation.h"

namespace pmf::stream {
namespace {

TrackedPerson Untracked(pipeline::PersonAnalysis analysis, bool social,
                        const social::EngagementConfig& zones) {
  TrackedPerson person;
  if (analysis.stature) person.height_m = analysis.stature->stature_m;
  person.attention = analysis.attention;
  if (social) person.zone = ZoneOf(analysis, zones);
  person.analysis = std::move(analysis);
  return person;
}

}  // namespace

std::vector<TrackedPerson> UntrackedPeople(std::vector<pipeline::PersonAnalysis> people,
                                           bool social, const social::EngagementConfig& zones) {
  std::vector<TrackedPerson> untracked;
  untracked.reserve(people.size());
  for (pipeline::PersonAnalysis& person : people) {
    untracked.push_back(Untracked(std::move(person), social, zones));
  }
  return untracked;
}

Stream::Stream(std::string id, const tracking::TrackerConfig& tracker,
               const pipeline::ReuseConfig& reuse, const SocialConfig& social)
    : id_(std::move(id)),
      tracker_(tracker),
      social_config_(social),
      memory_(std::make_shared<pipeline::StreamMemory>(reuse)) {}

TrackedFrame Stream::Track(std::vector<pipeline::PersonAnalysis> people, std::int64_t t_ms,
                           bool social) {
  std::vector<tracking::Observation> observations;
  observations.reserve(people.size());
  for (const pipeline::PersonAnalysis& person : people) {
    observations.push_back(ObservationOf(person));
  }
  TrackedFrame frame;
  // Untracked first: a person the tracker does not assign keeps what one
  // sighting says.
  frame.people = UntrackedPeople(std::move(people), social, social_config_.zones);
  for (const tracking::Assignment& assignment : tracker_.Update(observations, t_ms)) {
    TrackedPerson& person = frame.people[static_cast<std::size_t>(assignment.observation)];
    person.track_id = assignment.track_id;
    person.track_score = assignment.scores.general;
    // A tracked person's height is the track's, smoothed over frames.
    if (const tracking::Track* track = tracker_.Find(assignment.track_id)) {
      if (const auto stature = tracking::MedianStature(*track)) person.height_m = *stature;
    }
    if (social) {
      const SocialCues cues = social_.Observe(assignment.track_id, t_ms, social_config_,
                                              person.analysis, &frame.events);
      person.zone = cues.zone;
      person.waving = cues.waving;
      person.attention = cues.attention;
    }
    last_seen_as_[assignment.track_id] = person;
  }
  ForgetGone(t_ms, &frame.events);
  return frame;
}

void Stream::ForgetGone(std::int64_t t_ms, std::vector<SocialEvent>* events) {
  // One set of the live ids, not a Find (a linear scan) per remembered track.
  std::unordered_set<std::string_view> live;
  for (const tracking::Track* track : tracker_.Tracks()) live.insert(track->id);
  std::erase_if(last_seen_as_, [&](const auto& entry) { return !live.contains(entry.first); });
  social_.ForgetGone([&](std::string_view id) { return live.contains(id); }, t_ms, events);
}

core::StatusOr<const tracking::Track*> Stream::FindTrack(std::string_view track_id) const {
  if (track_id.empty()) return absl::InvalidArgumentError("track_id is required");
  const tracking::Track* track = tracker_.Find(track_id);
  if (track == nullptr) {
    return absl::NotFoundError(
        absl::StrCat("no track \"", std::string(track_id), "\" in stream \"", id_, "\""));
  }
  return track;
}

const TrackedPerson* Stream::LastSeenAs(std::string_view track_id) const {
  const auto found = last_seen_as_.find(track_id);
  return found == last_seen_as_.end() ? nullptr : &found->second;
}

std::vector<const tracking::Track*> Stream::Find(const PersonQuery& query) const {
  std::vector<const tracking::Track*> found;
  for (const tracking::Track* track : tracker_.Tracks()) {
    const TrackedPerson* last = LastSeenAs(track->id);
    if (last != nullptr && MatchesQuery(query, *last)) found.push_back(track);
  }
  return found;
}

double Stream::ForgetScoreOf(const tracking::Track& track) const {
  return tracker_.ForgetScoreOf(track, track.last_seen_ms);
}

bool Stream::SetRole(std::string_view track_id, tracking::Role role) {
  return tracker_.SetRole(track_id, role);
}

int Stream::Reset() {
  const int removed = tracker_.Reset();
  last_seen_as_.clear();
  social_.Clear();
  return removed;
}

std::int64_t Stream::CountFrame(std::int64_t server_now_ms) {
  last_frame_ms_ = server_now_ms;
  return ++frames_;
}

}  // namespace pmf::stream
