#include "client_rpc.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>

#include <grpcpp/support/client_interceptor.h>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"

namespace pmf::client {
namespace {

namespace fs = std::filesystem;

// Responses carry keypoints and every stage's results: a crowded image with
// every feature on can exceed gRPC's 4 MB default.
constexpr int kMaxReceiveBytes = 64 * 1024 * 1024;

// Adds "authorization: Bearer <token>" to every call of the channel.
class BearerToken final : public grpc::experimental::Interceptor {
 public:
  explicit BearerToken(std::string value) : value_(std::move(value)) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", value_});
    }
    methods->Proceed();
  }

 private:
  std::string value_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(std::string token) : value_("Bearer " + std::move(token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new BearerToken(value_);
  }

 private:
  std::string value_;
};

// The contents of the file an environment variable names; nullopt when the
// variable is unset. Exits (usage) when the file cannot be read: a command
// that was told to authenticate must not silently go without.
std::optional<std::string> FileFromEnvironment(const char* variable) {
  const char* path = std::getenv(variable);
  if (path == nullptr || *path == '\0') return std::nullopt;
  std::string error;
  std::optional<std::string> text = ReadFile(path, error);
  if (!text) {
    PrintError(std::string(variable) + ": " + error);
    std::exit(kExitUsage);
  }
  return text;
}

}  // namespace

void PrintError(const std::string& message) { std::cerr << "pmf: " << message << "\n"; }

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& server) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxReceiveBytes);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (const auto ca = FileFromEnvironment("PMF_TLS_CA_FILE")) {
    grpc::SslCredentialsOptions tls;
    tls.pem_root_certs = *ca;
    credentials = grpc::SslCredentials(tls);
  }
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  if (const auto token = FileFromEnvironment("PMF_TOKEN_FILE")) {
    interceptors.push_back(
        std::make_unique<BearerTokenFactory>(std::string(absl::StripAsciiWhitespace(*token))));
  }
  return grpc::experimental::CreateCustomChannelWithInterceptors(server, credentials, args,
                                                                 std::move(interceptors));
}

void SetDeadline(grpc::ClientContext& context, double timeout_s) {
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::system_clock::duration>(
                           std::chrono::duration<double>(timeout_s)));
}

void RouteToStream(grpc::ClientContext& context, const std::string& stream_id) {
  // The key of server/stream_route.h's kStreamIdMetadata.
  constexpr char kStreamIdMetadata[] = "pmf-stream-id";
  const bool printable = std::all_of(stream_id.begin(), stream_id.end(),
                                     [](char c) { return c >= 0x20 && c <= 0x7e; });
  if (!stream_id.empty() && printable) context.AddMetadata(kStreamIdMetadata, stream_id);
}

bool IsUnreachable(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::UNAVAILABLE;
}

std::string Unreachable(const std::string& server, const grpc::Status& status) {
  return "cannot reach pmf-server at " + server + ": " + status.error_message();
}

// gRPC's canonical code names, as in the grpc.Status docs.
std::string CodeName(grpc::StatusCode code) {
  // gRPC's codes are the canonical ones absl::StatusCode numbers alike.
  const std::string name = absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
  return name.empty() ? "code " + std::to_string(static_cast<int>(code)) : name;
}

SilencedStderr::SilencedStderr() {
  std::fflush(stderr);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null < 0) return;
  saved_ = ::dup(STDERR_FILENO);
  if (saved_ >= 0) ::dup2(null, STDERR_FILENO);
  ::close(null);
}

SilencedStderr::~SilencedStderr() {
  if (saved_ < 0) return;
  std::fflush(stderr);
  ::dup2(saved_, STDERR_FILENO);
  ::close(saved_);
}

// Reads a whole file; nullopt and `error` set when it cannot.
std::optional<std::string> ReadFile(const std::string& path, std::string& error) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    error = "cannot read " + path + ": is a directory";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read " + path + ": " + std::strerror(errno);
    return std::nullopt;
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) {
    error = "cannot read " + path + ": read error";
    return std::nullopt;
  }
  return std::move(bytes).str();
}

std::string DescribeFailure(const std::string& server, const grpc::Status& status) {
  if (IsUnreachable(status)) return Unreachable(server, status);
  return CodeName(status.error_code()) + ": " + status.error_message();
}

}  // namespace pmf::client
