#include "server/access.h"

#include <fstream>
#include <iterator>

#include <grpcpp/security/server_credentials.h>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

core::StatusOr<std::string> ReadWhole(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot read the ", std::string(what), " file ", path.string()));
  }
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Compares in time independent of where the strings differ, so the answer's
// timing does not tell a guesser how much of the token was right.
bool SameSecret(std::string_view a, std::string_view b) {
  unsigned char differ = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differ |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return differ == 0;
}

}  // namespace

core::Status AccessConfig::Validate() const {
  if (tls_cert_file.empty() != tls_key_file.empty()) {
    return absl::InvalidArgumentError(
        "access: tls_cert_file and tls_key_file go together (set both, or neither for "
        "plaintext)");
  }
  return absl::OkStatus();
}

grpc::Status TokenCheck::Check(const grpc::ServerContext& context) const {
  if (token_.empty()) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find(kAuthorizationKey);
  if (found == metadata.end()) {
    return ToGrpcStatus(absl::UnauthenticatedError(
        "this server needs a token: send metadata \"authorization: Bearer "
        "<token>\" (pmf CLI: PMF_TOKEN_FILE)"));
  }
  const std::string_view value(found->second.data(), found->second.size());
  const std::string_view prefix(kBearerPrefix);
  if (value.substr(0, prefix.size()) != prefix ||
      !SameSecret(value.substr(prefix.size()), token_)) {
    return ToGrpcStatus(absl::UnauthenticatedError("the authorization token is not this server's"));
  }
  return grpc::Status::OK;
}

core::StatusOr<std::string> LoadToken(const AccessConfig& config) {
  if (config.token_file.empty()) return std::string();
  PMF_ASSIGN_OR_RETURN(std::string text, ReadWhole(config.token_file, "access token"));
  std::string token(absl::StripAsciiWhitespace(text));
  if (token.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the access token file ", config.token_file.string(), " is empty"));
  }
  return token;
}

core::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const AccessConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  if (config.tls_cert_file.empty()) return grpc::InsecureServerCredentials();
  PMF_ASSIGN_OR_RETURN(std::string cert, ReadWhole(config.tls_cert_file, "TLS certificate"));
  PMF_ASSIGN_OR_RETURN(std::string key, ReadWhole(config.tls_key_file, "TLS key"));
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  return grpc::SslServerCredentials(options);
}

}  // namespace pmf::server
