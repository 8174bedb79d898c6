#include "server/track_rpcs.h"

#include <optional>

#include "pmf/stream/person_queries.h"
#include "server/proto_convert.h"
#include "server/track_convert.h"

namespace pmf::server {
namespace {

void AddTrack(const stream::Stream& stream, const tracking::Track& track,
              pmf::v1::TrackedPerson* out) {
  TrackToProto(track, stream.id(), stream.LastSeenAs(track.id), stream.ForgetScoreOf(track), out);
}

}  // namespace

core::Status TrackRpcs::List(const pmf::v1::ListTrackedPeopleRequest& request,
                             pmf::v1::ListTrackedPeopleResponse* response) {
  return streams_.With(request.stream_id(), false, NowMs(),
                       [&](stream::Stream& stream) -> core::Status {
                         for (const tracking::Track* track : stream.Tracks()) {
                           AddTrack(stream, *track, response->add_people());
                         }
                         return absl::OkStatus();
                       });
}

core::Status TrackRpcs::Get(const pmf::v1::GetTrackedPersonRequest& request,
                            pmf::v1::TrackedPerson* response) {
  return streams_.With(
      request.stream_id(), false, NowMs(), [&](stream::Stream& stream) -> core::Status {
        PMF_ASSIGN_OR_RETURN(const tracking::Track* track, stream.FindTrack(request.track_id()));
        AddTrack(stream, *track, response);
        return absl::OkStatus();
      });
}

core::Status TrackRpcs::SetRole(const pmf::v1::SetTrackRoleRequest& request,
                                pmf::v1::TrackedPerson* response) {
  PMF_ASSIGN_OR_RETURN(const tracking::Role role, RoleFromProto(request.role()));
  return streams_.With(
      request.stream_id(), false, NowMs(), [&](stream::Stream& stream) -> core::Status {
        PMF_ASSIGN_OR_RETURN(const tracking::Track* track, stream.FindTrack(request.track_id()));
        stream.SetRole(track->id, role);
        AddTrack(stream, *track, response);
        return absl::OkStatus();
      });
}

core::Status TrackRpcs::Reset(const pmf::v1::ResetTrackerRequest& request,
                              pmf::v1::ResetTrackerResponse* response) {
  return streams_.With(request.stream_id(), false, NowMs(),
                       [&](stream::Stream& stream) -> core::Status {
                         response->set_removed_tracks(stream.Reset());
                         return absl::OkStatus();
                       });
}

core::Status TrackRpcs::Find(const pmf::v1::FindPeopleRequest& request,
                             pmf::v1::FindPeopleResponse* response) {
  const std::optional<stream::PersonQuery> query = QueryFromProto(request);
  return streams_.With(request.stream_id(), false, NowMs(),
                       [&](stream::Stream& stream) -> core::Status {
                         if (!query) return absl::OkStatus();  // asks for what nobody has
                         for (const tracking::Track* track : stream.Find(*query)) {
                           AddTrack(stream, *track, response->add_people());
                         }
                         return absl::OkStatus();
                       });
}

core::Status TrackRpcs::Describe(const pmf::v1::DescribePersonRequest& request,
                                 pmf::v1::DescribePersonResponse* response) {
  return streams_.With(
      request.stream_id(), false, NowMs(), [&](stream::Stream& stream) -> core::Status {
        PMF_ASSIGN_OR_RETURN(const tracking::Track* track, stream.FindTrack(request.track_id()));
        const stream::TrackedPerson* last = stream.LastSeenAs(track->id);
        response->set_sentence(last == nullptr ? "a person" : stream::DescribeInWords(*last));
        return absl::OkStatus();
      });
}

}  // namespace pmf::server
