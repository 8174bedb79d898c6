// The fleet's routing rule for calls that name a stream (issue 22,
// docs/fleet.md). A stream's tracks live in the memory of one server. In a
// fleet, the load balancer picks the server of a call by a consistent hash on
// the gRPC metadata pmf-stream-id (docker/balancer/nginx.conf), so every
// call naming a stream must carry its stream_id there too: a call that does
// not would land on any server, which would start a second, empty tracker for
// the stream (Analyze) or not know it (the tracker RPCs). A server told it is
// one of a fleet (tracking.fleet_routing) refuses such a call instead, with
// FAILED_PRECONDITION saying what to send.
#pragma once

#include <string_view>

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"

namespace pmf::server {

// The metadata key (lower case, as gRPC sends keys; nginx sees it as the
// header pmf-stream-id, $http_pmf_stream_id).
inline constexpr char kStreamIdMetadata[] = "pmf-stream-id";

// OK when `fleet_routing` is off, `stream_id` is empty (nothing to route) or
// the call's pmf-stream-id metadata is exactly `stream_id`; else
// FAILED_PRECONDITION naming the metadata, the value it needs and what the
// call carried. A stream_id that a metadata value cannot carry (bytes other
// than printable ASCII) is refused in a fleet the same way.
core::Status CheckStreamRoute(const grpc::ServerContext& context, std::string_view stream_id,
                              bool fleet_routing);

// Whether `stream_id` can be sent as the value of a metadata entry: gRPC
// allows printable ASCII (0x20-0x7E) in a non-binary value.
bool RoutableStreamId(std::string_view stream_id);

}  // namespace pmf::server
