// The tracker RPCs on a stream's tracks (modules/stream): list, get, set a
// role, reset, find by what they look like, describe in words.
#pragma once

#include "pmf/core/status.h"
#include "pmf/stream/streams.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

class TrackRpcs {
 public:
  // `streams` outlives this.
  explicit TrackRpcs(stream::Streams& streams) : streams_(streams) {}

  // Each: NOT_FOUND for a stream never analysed (or expired); those naming a
  // track: INVALID_ARGUMENT without one, NOT_FOUND for an unknown one.
  core::Status List(const pmf::v1::ListTrackedPeopleRequest& request,
                    pmf::v1::ListTrackedPeopleResponse* response);
  core::Status Get(const pmf::v1::GetTrackedPersonRequest& request,
                   pmf::v1::TrackedPerson* response);
  core::Status SetRole(const pmf::v1::SetTrackRoleRequest& request,
                       pmf::v1::TrackedPerson* response);
  core::Status Reset(const pmf::v1::ResetTrackerRequest& request,
                     pmf::v1::ResetTrackerResponse* response);
  core::Status Find(const pmf::v1::FindPeopleRequest& request,
                    pmf::v1::FindPeopleResponse* response);
  core::Status Describe(const pmf::v1::DescribePersonRequest& request,
                        pmf::v1::DescribePersonResponse* response);

 private:
  stream::Streams& streams_;
};

}  // namespace pmf::server
