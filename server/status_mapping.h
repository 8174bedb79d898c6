// absl::Status -> grpc::Status, and the exception guard every RPC runs in.
// The only place where the two error models meet.
#pragma once

#include <exception>
#include <string_view>
#include <utility>

#include <grpcpp/support/status.h>

#include "pmf/core/status.h"

namespace pmf::server {

// Same code, same message; absl and gRPC share the canonical code numbering
// but the mapping is spelled out so a change on either side cannot slip in.
grpc::Status ToGrpcStatus(const absl::Status& status);

// INTERNAL status for an exception that escaped an RPC handler; logs it.
grpc::Status InternalErrorFromException(std::string_view rpc, const char* what);

// Runs an RPC body so that nothing it throws can take the server down.
template <typename Body>
grpc::Status GuardRpc(std::string_view rpc, Body&& body) {
  try {
    return std::forward<Body>(body)();
  } catch (const std::exception& e) {
    return InternalErrorFromException(rpc, e.what());
  } catch (...) {
    return InternalErrorFromException(rpc, "unknown exception");
  }
}

}  // namespace pmf::server
