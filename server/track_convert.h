// Between the wire and a stream (modules/stream): tracked people and social
// events to protos, TrackedPerson from a track, FindPeople's query, roles
// both ways.
#pragma once

#include <optional>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/stream/person_queries.h"
#include "pmf/stream/social_events.h"
#include "pmf/stream/stream.h"
#include "pmf/stream/tracked_person.h"
#include "pmf/tracking/tracker.h"
#include "pmf/v1/people.pb.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// INVALID_ARGUMENT for TRACK_ROLE_UNSPECIFIED or an unknown value.
core::StatusOr<tracking::Role> RoleFromProto(int role);
pmf::v1::TrackRole RoleToProto(tracking::Role role);

// Everything the pipeline found (proto_convert.h) plus the track's id,
// score and height and the social cues.
void ToProto(const stream::TrackedPerson& person, pmf::v1::Person* out);
void ToProto(const stream::SocialEvent& event, pmf::v1::SocialEvent* out);
// The frame's people and events; appends to what `out` holds.
void ToProto(const stream::TrackedFrame& frame, pmf::v1::AnalyzeResponse* out);

// `last_seen_as` may be null (then left unset).
void TrackToProto(const tracking::Track& track, std::string_view stream_id,
                  const stream::TrackedPerson* last_seen_as, double forget_score,
                  pmf::v1::TrackedPerson* out);

// FindPeople's criteria. nullopt when one names a value this build does not
// know (a newer client's enum): no person has it, so nobody matches.
std::optional<stream::PersonQuery> QueryFromProto(const pmf::v1::FindPeopleRequest& request);

}  // namespace pmf::server
