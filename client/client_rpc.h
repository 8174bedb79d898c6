// What every pmf subcommand that talks to pmf-server shares: the channel,
// deadlines, error wording and file reading.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

namespace pmf::client {

// Exit codes: 0 success, 1 a failed image or call, 2 bad command line.
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

void PrintError(const std::string& message);

// A channel that accepts responses up to 64 MB: a crowded image with every
// feature on can exceed gRPC's 4 MB default. PMF_TLS_CA_FILE (PEM) makes it a
// TLS channel trusting that CA; PMF_TOKEN_FILE sends that file's token on
// every call (server/access.h). Exits with a usage error when either names a
// file that cannot be read.
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& server);
void SetDeadline(grpc::ClientContext& context, double timeout_s);
// Sends `stream_id` as the call's pmf-stream-id metadata, on which a fleet's
// load balancer picks the server holding that stream's tracks (docs/fleet.md;
// the server's side is server/stream_route.h). Nothing for an empty id or one
// a metadata value cannot carry (not printable ASCII): a fleet's server then
// says why it refuses the call.
void RouteToStream(grpc::ClientContext& context, const std::string& stream_id);
bool IsUnreachable(const grpc::Status& status);
// "cannot reach pmf-server at ADDR: ..."
std::string Unreachable(const std::string& server, const grpc::Status& status);
// gRPC's canonical code names, as in the grpc.Status docs.
std::string CodeName(grpc::StatusCode code);
// "cannot reach ..." for UNAVAILABLE, else "CODE: message".
std::string DescribeFailure(const std::string& server, const grpc::Status& status);

// While alive, whatever the process writes to stderr (fd 2) goes nowhere:
// OpenCV's backends, GStreamer, libpng and libjpeg print their own warnings
// there ("libpng warning: ...", "[ WARN:0] global ... cap_gstreamer.cpp"), and
// an error must stay one line of ours. The CLI is single-threaded where used.
class SilencedStderr {
 public:
  SilencedStderr();
  ~SilencedStderr();
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_ = -1;  // dup of the real fd 2; -1 when nothing was redirected
};

// Reads a whole file; nullopt and `error` set when it cannot.
std::optional<std::string> ReadFile(const std::string& path, std::string& error);

}  // namespace pmf::client
