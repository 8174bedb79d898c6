#include "server/stream_route.h"

#include <optional>
#include <string>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

// The call's pmf-stream-id, or nullopt when it has none (gRPC keeps keys in
// lower case).
std::optional<std::string> StreamIdMetadata(const grpc::ServerContext& context) {
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find(grpc::string_ref(kStreamIdMetadata));
  if (found == metadata.end()) return std::nullopt;
  return std::string(found->second.data(), found->second.size());
}

// In double quotes, C-escaped: an id may hold any byte.
std::string Quoted(std::string_view text) {
  // Debian's Abseil has its own string_view, not std's.
  return absl::StrCat("\"", absl::CHexEscape(absl::string_view(text.data(), text.size())), "\"");
}

// What every refusal says first: why the rule exists and what to send.
std::string RuleFor(std::string_view stream_id) {
  const std::string quoted = Quoted(stream_id);
  return absl::StrCat(
      "this server is one of a fleet (tracking.fleet_routing): a call naming stream_id ", quoted,
      " must carry it as the gRPC metadata ", kStreamIdMetadata, ": ", quoted,
      ", on which the load balancer picks the server that holds the stream's tracks "
      "(docs/fleet.md)");
}

}  // namespace

bool RoutableStreamId(std::string_view stream_id) {
  for (const char c : stream_id) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

core::Status CheckStreamRoute(const grpc::ServerContext& context, std::string_view stream_id,
                              bool fleet_routing) {
  if (!fleet_routing || stream_id.empty()) return absl::OkStatus();
  if (!RoutableStreamId(stream_id)) {
    return absl::FailedPreconditionError(absl::StrCat(
        RuleFor(stream_id), "; metadata carries printable ASCII only, so use such a stream_id"));
  }
  const std::optional<std::string> sent = StreamIdMetadata(context);
  if (!sent) {
    return absl::FailedPreconditionError(
        absl::StrCat(RuleFor(stream_id), "; the call has no ", kStreamIdMetadata));
  }
  if (*sent != stream_id) {
    return absl::FailedPreconditionError(absl::StrCat(RuleFor(stream_id), "; the call's ",
                                                      kStreamIdMetadata, " is ", Quoted(*sent)));
  }
  return absl::OkStatus();
}

}  // namespace pmf::server
