// Between the wire and the tracker: an observation from an analysed proto
// Person, a TrackedPerson from a track, roles both ways.
#pragma once

#include <cstdint>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/tracking/tracker.h"
#include "pmf/v1/people.pb.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// Position (robot frame) when the position stage ran, the face identity when
// one matched, the dominant shirt / trousers colours when seen.
tracking::Observation ObservationFromPerson(const pmf::v1::Person& person);

// INVALID_ARGUMENT for TRACK_ROLE_UNSPECIFIED or an unknown value.
core::StatusOr<tracking::Role> RoleFromProto(int role);
pmf::v1::TrackRole RoleToProto(tracking::Role role);

// `last_seen_as` may be null (then left unset).
void TrackToProto(const tracking::Track& track, std::string_view stream_id,
                  const pmf::v1::Person* last_seen_as, double forget_score,
                  pmf::v1::TrackedPerson* out);

}  // namespace pmf::server
