// What the RPC fuzz targets share: one real pmf server in the process (real
// models, a fresh data dir removed at exit), reached over loopback TCP, and
// the rule that decides what counts as a finding.
//
// A fuzz input is one call:
//   byte 0      which RPC (modulo the target's RPC count)
//   byte 1      how a stream call is driven (StreamMode)
//   then        messages, each a little-endian uint16 length and that many
//               bytes (the last may be cut short); a unary call sends the
//               first one's bytes unparsed, so the server's own parser sees
//               hostile bytes; a stream sends each one that parses.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/grpcpp.h>

namespace pmf::fuzz {

struct FuzzCall {
  std::uint8_t rpc = 0;
  std::uint8_t mode = 0;
  std::vector<std::string> messages;
};

// Bits of FuzzCall::mode for stream calls.
inline constexpr std::uint8_t kCancelMidway = 1;  // TryCancel after half the messages
inline constexpr std::uint8_t kReadAsYouGo = 2;   // read one answer after each write

// At most this many messages per call: longer streams add time, not paths.
inline constexpr std::size_t kMaxMessages = 16;

FuzzCall ParseFuzzCall(std::span<const std::uint8_t> input);
// The inverse, for the seed corpus (make_seeds.cc).
std::string SerializeFuzzCall(const FuzzCall& call);

// The shared server, started on first use with the default config but a
// small gallery and image limits (kFuzzMaxPixels), so one input stays cheap.
std::shared_ptr<grpc::Channel> FuzzServerChannel();

inline constexpr std::int64_t kFuzzMaxPixels = 1'000'000;  // [px]

// A deadline every call gets: a call still running after it is a hang.
std::chrono::system_clock::time_point CallDeadline();

// Aborts (a libFuzzer finding) when `status` is one no request may cause:
// INTERNAL, UNKNOWN, DATA_LOSS (a bug escaped), UNAVAILABLE (the server went
// away), DEADLINE_EXCEEDED (a hang) or UNIMPLEMENTED (a method went missing).
void CheckStatus(std::string_view rpc, const grpc::Status& status);

// Sends `bytes` as the request of unary `method` ("/pmf.v1.X/Y") and checks
// the status. `parses`: whether the bytes are a valid request message. When
// they are not, gRPC C++ itself answers INTERNAL (with no message) before
// any pmf code runs; that one answer is allowed then.
void CallUnaryRaw(grpc::Channel& channel, const std::string& method, const std::string& bytes,
                  bool parses);

// A unary method and whether bytes parse as its request type.
struct UnaryMethod {
  const char* path;  // "/pmf.v1.X/Y"
  bool (*parses)(const std::string& bytes);
};

// Calls `method` with the first message of `call` (empty without one).
void CallUnary(grpc::Channel& channel, const UnaryMethod& method, const FuzzCall& call);

template <typename Request>
bool Parses(const std::string& bytes) {
  Request request;
  return request.ParseFromString(bytes);
}

// Drives a bidirectional stream with the messages of `call` that parse as
// Request, per its mode, and checks the status.
template <typename Request, typename Response, typename Open>
void DriveBidiStream(std::string_view rpc, const FuzzCall& call, Open&& open) {
  grpc::ClientContext context;
  context.set_deadline(CallDeadline());
  auto stream = open(&context);
  const std::size_t cancel_after =
      (call.mode & kCancelMidway) != 0 ? call.messages.size() / 2 : call.messages.size() + 1;
  Response response;
  std::size_t sent = 0;
  bool cancelled = false;
  for (const std::string& bytes : call.messages) {
    if (sent == cancel_after) {
      context.TryCancel();
      cancelled = true;
      break;
    }
    Request request;
    if (!request.ParseFromString(bytes)) continue;
    if (!stream->Write(request)) break;
    ++sent;
    if ((call.mode & kReadAsYouGo) != 0 && !stream->Read(&response)) break;
  }
  if (!cancelled) stream->WritesDone();
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  if (!cancelled) CheckStatus(rpc, status);
}

// Sends the messages of `call` that parse as Request on a client stream
// (cancelling half-way per its mode) and checks the status.
template <typename Request, typename Response, typename Open>
void DriveClientStream(std::string_view rpc, const FuzzCall& call, Open&& open) {
  grpc::ClientContext context;
  context.set_deadline(CallDeadline());
  Response response;
  auto stream = open(&context, &response);
  const bool cancel = (call.mode & kCancelMidway) != 0;
  std::size_t index = 0;
  for (const std::string& bytes : call.messages) {
    if (cancel && index++ == call.messages.size() / 2) break;
    Request request;
    if (!request.ParseFromString(bytes)) continue;
    if (!stream->Write(request)) break;
  }
  if (cancel) {
    context.TryCancel();
    stream->Finish();
    return;
  }
  stream->WritesDone();
  CheckStatus(rpc, stream->Finish());
}

}  // namespace pmf::fuzz
