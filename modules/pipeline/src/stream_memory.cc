#include "pmf/pipeline/stream_memory.h"

#include <algorithm>
#include <utility>

namespace pmf::pipeline {

core::Status ReuseConfig::Validate() const {
  if (face_recheck_ms < 0) {
    return absl::InvalidArgumentError("reuse.face_recheck_ms must be >= 0 (0 = never carry)");
  }
  if (!(max_carried_distance >= 0.0f && max_carried_distance <= 2.0f)) {
    return absl::InvalidArgumentError("reuse.max_carried_distance must be in [0, 2]");
  }
  if (!(min_overlap > 0.0 && min_overlap <= 1.0)) {
    return absl::InvalidArgumentError("reuse.min_overlap must be in (0, 1]");
  }
  if (!(min_overlap_ratio >= 1.0 && min_overlap_ratio <= 100.0)) {
    return absl::InvalidArgumentError("reuse.min_overlap_ratio must be in [1, 100]");
  }
  if (max_frame_gap_ms < 0)
    return absl::InvalidArgumentError("reuse.max_frame_gap_ms must be >= 0");
  if (unknown_face_recheck_ms < 0) {
    return absl::InvalidArgumentError(
        "reuse.unknown_face_recheck_ms must be >= 0 (0 = never carry an unknown face)");
  }
  if (second_look_every_frames < 0 || second_look_every_frames > 300) {
    return absl::InvalidArgumentError(
        "reuse.second_look_every_frames must be in [0, 300] (0 = a second look every frame)");
  }
  if (!(second_look_max_keypoint_change >= 0.0 && second_look_max_keypoint_change <= 10.0)) {
    return absl::InvalidArgumentError("reuse.second_look_max_keypoint_change must be in [0, 10]");
  }
  if (far_people_every_frames < 0 || far_people_every_frames > 300) {
    return absl::InvalidArgumentError(
        "reuse.far_people_every_frames must be in [0, 300] (0 or 1 = tiles on every frame)");
  }
  return absl::OkStatus();
}

namespace {

// Index of the box in `boxes` overlapping `box` most, when that overlap is at
// least `min_overlap` and `ratio` times every other one's.
template <typename BoxOf>
std::optional<std::size_t> ClearBest(const core::Box& box, std::size_t count, BoxOf box_of,
                                     double min_overlap, double ratio) {
  std::optional<std::size_t> best;
  double best_overlap = 0.0;
  double second = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    const double overlap = core::IntersectionOverUnion(box, box_of(j));
    if (overlap > best_overlap) {
      second = best_overlap;
      best_overlap = overlap;
      best = j;
    } else {
      second = std::max(second, overlap);
    }
  }
  if (!best || best_overlap < min_overlap || best_overlap < ratio * second) return std::nullopt;
  return best;
}

// Index into `previous` (entries with a .box) of the person `person`
// continues, if unambiguous.
template <typename Entry>
std::optional<std::size_t> Continues(const std::vector<core::Person>& people, std::size_t person,
                                     const std::vector<Entry>& previous,
                                     const ReuseConfig& config) {
  const std::optional<std::size_t> match = ClearBest(
      people[person].bbox, previous.size(), [&](std::size_t j) { return previous[j].box; },
      config.min_overlap, config.min_overlap_ratio);
  if (!match) return std::nullopt;
  // And the other way round: that previous box's clear best is this person.
  const std::optional<std::size_t> back = ClearBest(
      previous[*match].box, people.size(), [&](std::size_t k) { return people[k].bbox; },
      config.min_overlap, config.min_overlap_ratio);
  if (back != person) return std::nullopt;
  return match;
}

// Whether a frame at `previous_ms` may hand results to one at `now_ms`: not
// when the stream paused (no previous frame, one out of order, or more than
// max_frame_gap_ms ago).
bool Recent(std::optional<std::int64_t> previous_ms, std::int64_t now_ms,
            const ReuseConfig& config) {
  return previous_ms && now_ms >= *previous_ms && now_ms - *previous_ms <= config.max_frame_gap_ms;
}

// Per person, Continues(); all nullopt unless the previous frame is Recent.
template <typename Entry>
std::vector<std::optional<std::size_t>> Continued(const std::vector<core::Person>& people,
                                                  std::int64_t now_ms,
                                                  const std::vector<Entry>& previous,
                                                  std::optional<std::int64_t> previous_ms,
                                                  const ReuseConfig& config) {
  std::vector<std::optional<std::size_t>> continued(people.size());
  if (!Recent(previous_ms, now_ms, config)) return continued;
  for (std::size_t i = 0; i < people.size(); ++i) {
    continued[i] = Continues(people, i, previous, config);
  }
  return continued;
}

// Whether a face result `age_ms` old is an answer the next frame may carry:
// a clear match until its re-check, or a face too small to learn or match
// (failed the quality gate; FaceStage::StillCarried looks again once it has
// grown) until its own. A usable face that matched nobody is looked at again.
bool Settled(const FaceResult& face, std::int64_t age_ms, const ReuseConfig& config) {
  if (face.identity_id.empty()) return !face.usable && age_ms < config.unknown_face_recheck_ms;
  return face.distance <= config.max_carried_distance && age_ms < config.face_recheck_ms;
}

}  // namespace

std::vector<std::optional<Carried<FaceResult>>> StreamMemory::FacesToCarry(
    const std::vector<core::Person>& people, std::int64_t now_ms) const {
  std::vector<std::optional<Carried<FaceResult>>> carried(people.size());
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::vector<std::optional<std::size_t>> continued =
      Continued(people, now_ms, faces_.value, faces_.ms, config_);
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (!continued[i]) continue;
    const std::optional<Carried<FaceResult>>& face = faces_.value[*continued[i]].face;
    if (!face || !Settled(face->value, now_ms - face->computed_ms, config_)) continue;
    carried[i] = face;
    carried[i]->value.learned_now = false;  // it was learned when it was computed
  }
  return carried;
}

std::vector<std::string> StreamMemory::PreviousIdentities(const std::vector<core::Person>& people,
                                                          std::int64_t now_ms) const {
  std::vector<std::string> identities(people.size());
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::vector<std::optional<std::size_t>> continued =
      Continued(people, now_ms, faces_.value, faces_.ms, config_);
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (continued[i] && faces_.value[*continued[i]].face) {
      identities[i] = faces_.value[*continued[i]].face->value.identity_id;
    }
  }
  return identities;
}

std::vector<std::optional<face::FaceCrop>> StreamMemory::MeshCropsToCarry(
    const std::vector<core::Person>& people, std::int64_t now_ms) const {
  std::vector<std::optional<face::FaceCrop>> carried(people.size());
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::vector<std::optional<std::size_t>> continued =
      Continued(people, now_ms, mesh_crops_.value, mesh_crops_.ms, config_);
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (continued[i]) carried[i] = mesh_crops_.value[*continued[i]].next_crop;
  }
  return carried;
}

void StreamMemory::RememberMeshCrops(std::vector<MeshSeen> people, std::int64_t now_ms) {
  const std::lock_guard<std::mutex> lock(mutex_);
  mesh_crops_.Offer(std::move(people), now_ms);
}

std::vector<std::optional<SecondLook>> StreamMemory::SecondLooks(
    const std::vector<core::Person>& people, std::int64_t now_ms) const {
  std::vector<std::optional<SecondLook>> looks(people.size());
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::vector<std::optional<std::size_t>> continued =
      Continued(people, now_ms, looks_.value, looks_.ms, config_);
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (continued[i]) looks[i] = looks_.value[*continued[i]].look;
  }
  return looks;
}

void StreamMemory::RememberSecondLooks(std::vector<LookSeen> people, std::int64_t now_ms) {
  const std::lock_guard<std::mutex> lock(mutex_);
  looks_.Offer(std::move(people), now_ms);
}

std::optional<FarPeopleSeen> StreamMemory::FarPeopleToCarry(std::int64_t now_ms) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!Recent(far_people_.ms, now_ms, config_)) return std::nullopt;
  if (far_people_.value.frames_since + 1 >= config_.far_people_every_frames) return std::nullopt;
  return far_people_.value;
}

void StreamMemory::RememberFarPeople(FarPeopleSeen seen, std::int64_t now_ms) {
  const std::lock_guard<std::mutex> lock(mutex_);
  far_people_.Offer(std::move(seen), now_ms);
}

void StreamMemory::Remember(std::vector<Seen> people, std::int64_t now_ms) {
  const std::lock_guard<std::mutex> lock(mutex_);
  faces_.Offer(std::move(people), now_ms);
}

}  // namespace pmf::pipeline
