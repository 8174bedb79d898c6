// Who may call: a real pmf server (without the pose model: access does not
// need it) with a bearer token and with TLS, and real gRPC clients with and
// without the token and the certificate. The certificate is made for the
// test by the openssl command (Debian's openssl package).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <future>

#include <grpcpp/generic/generic_stub.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "pmf/v1/following.grpc.pb.h"
#include "tests/server/cli_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

constexpr char kToken[] = "7f3c9a1e-robot-lobby-token";

std::filesystem::path Scratch() {
  const auto dir = FreshDataDir().string() + "-access";
  std::filesystem::create_directories(dir);
  return dir;
}

void Write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

ServerConfig ModelLessConfig() {
  ServerConfig config;
  config.pipeline.pose.model_path = "/nonexistent/movenet_multipose_lightning.onnx";
  return config;
}

// A model-less server in-process that requires kToken, kept in `dir`/token.
core::StatusOr<InProcessServer> StartTokenServer(const std::filesystem::path& dir) {
  Write(dir / "token", kToken);
  ServerConfig config = ModelLessConfig();
  config.access.token_file = dir / "token";
  return StartServer(config);
}

// ListFaces with `token` ("" = none) on `channel`.
grpc::Status ListFaces(const std::shared_ptr<grpc::Channel>& channel, const std::string& token) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
  pmf::v1::ListFacesResponse response;
  return pmf::v1::PeopleManagement::NewStub(channel)->ListFaces(&context, {}, &response);
}

grpc::health::v1::HealthCheckResponse::ServingStatus Health(
    const std::shared_ptr<grpc::Channel>& channel, grpc::Status* status) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckResponse response;
  *status = grpc::health::v1::Health::NewStub(channel)->Check(&context, {}, &response);
  return response.status();
}

TEST(AccessTest, EveryCallButHealthNeedsTheToken) {
  const auto dir = Scratch();
  Write(dir / "token", std::string("  ") + kToken + "\n");  // whitespace is not part of it
  ServerConfig config = ModelLessConfig();
  config.access.token_file = dir / "token";
  auto running = StartServer(config);
  ASSERT_TRUE(running.ok()) << running.status();

  const grpc::Status none = ListFaces(running->channel, "");
  EXPECT_EQ(none.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(none.error_message(), HasSubstr("needs a token"));
  const grpc::Status wrong = ListFaces(running->channel, "guess");
  EXPECT_EQ(wrong.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(wrong.error_message(), ::testing::Not(HasSubstr(kToken)));
  EXPECT_TRUE(ListFaces(running->channel, kToken).ok());

  // The token is checked before anything else looks at the request.
  {
    grpc::ClientContext context;
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status =
        running->People()->Analyze(&context, pmf::v1::AnalyzeRequest{}, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext context;
    pmf::v1::ListTargetModelsResponse response;
    const grpc::Status status = pmf::v1::PersonFollowing::NewStub(running->channel)
                                    ->ListTargetModels(&context, {}, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  grpc::Status status;
  EXPECT_EQ(Health(running->channel, &status), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_TRUE(status.ok()) << "health needs no token: " << status.error_message();
  std::filesystem::remove_all(dir);
}

// gRPC server reflection's method, called with one empty request: its
// status says whether the server offers reflection at all.
grpc::Status CallReflection(const std::shared_ptr<grpc::Channel>& channel) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice empty("");
  const grpc::ByteBuffer request(&empty, 1);  // a default ByteBuffer is not a message
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                 grpc::StubOptions(), &request, &response,
                 [&done](grpc::Status status) { done.set_value(std::move(status)); });
  return done.get_future().get();
}

// Reflection cannot check a token, so with one it is not served: a caller
// without the token cannot even list the services.
TEST(AccessTest, ReflectionIsOffWhenATokenIsRequired) {
  auto open = StartServer(ModelLessConfig());
  ASSERT_TRUE(open.ok()) << open.status();
  EXPECT_NE(CallReflection(open->channel).error_code(), grpc::StatusCode::UNIMPLEMENTED)
      << "without a token the server offers reflection (grpcurl works)";

  const auto dir = Scratch();
  auto guarded = StartTokenServer(dir);
  ASSERT_TRUE(guarded.ok()) << guarded.status();
  EXPECT_EQ(CallReflection(guarded->channel).error_code(), grpc::StatusCode::UNIMPLEMENTED);
  std::filesystem::remove_all(dir);
}

TEST(AccessTest, TlsWithATokenServesOnlyTrustingClientsThatCarryIt) {
  const auto dir = Scratch();
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
      (dir / "key.pem").string() + " -out " + (dir / "cert.pem").string() + " 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << "openssl failed: " << command;
  Write(dir / "token", kToken);
  ServerConfig config = ModelLessConfig();
  config.access.token_file = dir / "token";
  config.access.tls_cert_file = dir / "cert.pem";
  config.access.tls_key_file = dir / "key.pem";
  auto running = StartServer(config);
  ASSERT_TRUE(running.ok()) << running.status();
  const std::string address = "127.0.0.1:" + std::to_string(running->server->port());

  std::ifstream cert_in(dir / "cert.pem");
  grpc::SslCredentialsOptions tls;
  tls.pem_root_certs.assign(std::istreambuf_iterator<char>(cert_in), {});
  const auto trusting = grpc::CreateChannel(address, grpc::SslCredentials(tls));
  EXPECT_TRUE(ListFaces(trusting, kToken).ok());
  EXPECT_EQ(ListFaces(trusting, "").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  grpc::Status status;
  EXPECT_EQ(Health(trusting, &status), grpc::health::v1::HealthCheckResponse::SERVING);

  // Plaintext, or TLS without trusting the certificate, does not get through.
  const auto plaintext = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  EXPECT_EQ(ListFaces(plaintext, kToken).error_code(), grpc::StatusCode::UNAVAILABLE);
  const auto untrusting =
      grpc::CreateChannel(address, grpc::SslCredentials(grpc::SslCredentialsOptions{}));
  EXPECT_EQ(ListFaces(untrusting, kToken).error_code(), grpc::StatusCode::UNAVAILABLE);
  std::filesystem::remove_all(dir);
}

TEST(AccessTest, TheCliSendsTheTokenOfPmfTokenFile) {
  const auto dir = Scratch();
  auto running = StartTokenServer(dir);
  ASSERT_TRUE(running.ok()) << running.status();
  const std::string address = "127.0.0.1:" + std::to_string(running->server->port());

  ::unsetenv("PMF_TOKEN_FILE");
  const CliRun without = Pmf({"faces", "list", "--server", address});
  EXPECT_EQ(without.exit_code, 1) << without.output;
  EXPECT_THAT(without.output, HasSubstr("UNAUTHENTICATED"));
  EXPECT_EQ(Pmf({"health", "--server", address}).exit_code, 0) << "health needs no token";

  ::setenv("PMF_TOKEN_FILE", (dir / "token").c_str(), 1);
  const CliRun with = Pmf({"faces", "list", "--server", address});
  EXPECT_EQ(with.exit_code, 0) << with.output;
  ::setenv("PMF_TOKEN_FILE", (dir / "no-such-file").c_str(), 1);
  const CliRun unreadable = Pmf({"faces", "list", "--server", address});
  EXPECT_EQ(unreadable.exit_code, 2) << unreadable.output;
  EXPECT_THAT(unreadable.output, HasSubstr("PMF_TOKEN_FILE"));
  ::unsetenv("PMF_TOKEN_FILE");
  std::filesystem::remove_all(dir);
}

TEST(AccessTest, TheDataDirIsItsOwnersAlone) {
  auto running = StartServer(ModelLessConfig());
  ASSERT_TRUE(running.ok()) << running.status();
  EXPECT_EQ(std::filesystem::status(running->data_dir).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_all);
}

TEST(AccessTest, ABadAccessConfigStopsTheServerFromStarting) {
  const auto dir = Scratch();
  ServerConfig config = ModelLessConfig();
  config.access.tls_cert_file = dir / "cert.pem";  // without its key
  EXPECT_EQ(StartServer(config).status().code(), absl::StatusCode::kInvalidArgument);

  config = ModelLessConfig();
  config.access.token_file = dir / "missing-token";
  const auto missing = StartServer(config);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(missing.status().message(), HasSubstr("missing-token"));

  Write(dir / "empty-token", "\n");
  config.access.token_file = dir / "empty-token";
  EXPECT_EQ(StartServer(config).status().code(), absl::StatusCode::kFailedPrecondition);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing
