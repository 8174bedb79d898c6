// Who may call pmf-server: optional TLS (a server certificate and key) and an
// optional bearer token that every call but health must carry, as gRPC
// metadata "authorization: Bearer <token>". Without either the server is for
// its own machine only: it listens on loopback by default (ServerOptions).
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"
#include "server/server_metrics.h"
#include "server/status_mapping.h"

namespace pmf::server {

struct AccessConfig {
  // A file holding the token (surrounding whitespace ignored); empty = no
  // token required. A file, not a flag: a command line is visible to every
  // user of the machine.
  std::filesystem::path token_file;
  // PEM files; both or neither. Neither = plaintext gRPC.
  std::filesystem::path tls_cert_file;
  std::filesystem::path tls_key_file;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("token_file", token_file);
    f("tls_cert_file", tls_cert_file);
    f("tls_key_file", tls_key_file);
  }
  core::Status Validate() const;
};

// The metadata key and scheme of the token (RFC 6750's header, lower-case as
// gRPC metadata keys must be).
inline constexpr char kAuthorizationKey[] = "authorization";
inline constexpr char kBearerPrefix[] = "Bearer ";

class TokenCheck {
 public:
  TokenCheck() = default;  // every call passes
  // Empty `token`: every call passes.
  explicit TokenCheck(std::string token) : token_(std::move(token)) {}

  // OK, or UNAUTHENTICATED saying whether the token was missing or wrong
  // (never what it should have been).
  grpc::Status Check(const grpc::ServerContext& context) const;
  bool required() const { return !token_.empty(); }

 private:
  std::string token_;
};

// GuardRpc (status_mapping.h) after the token check: a call without the
// right token does not reach `body`. Every call of both services passes
// here, so its answer is counted and timed here (server_metrics.h).
template <typename Body>
grpc::Status GuardRpc(const grpc::ServerContext& context, const TokenCheck& access,
                      std::string_view rpc, Body&& body) {
  const auto start = std::chrono::steady_clock::now();
  grpc::Status status = access.Check(context);
  if (status.ok()) status = GuardRpc(rpc, std::forward<Body>(body));
  RecordRpc(rpc, status.error_code(), std::chrono::steady_clock::now() - start);
  return status;
}

// The token in `config.token_file` (empty when none is configured);
// FAILED_PRECONDITION when the file cannot be read or holds no token.
core::StatusOr<std::string> LoadToken(const AccessConfig& config);

// TLS credentials from the PEM files, or insecure ones when none are set;
// FAILED_PRECONDITION naming a file that cannot be read.
core::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const AccessConfig& config);

}  // namespace pmf::server
