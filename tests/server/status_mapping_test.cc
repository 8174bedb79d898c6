#include "server/status_mapping.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

namespace pmf::server {
namespace {

using ::testing::HasSubstr;

TEST(ToGrpcStatusTest, OkIsOk) { EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok()); }

TEST(ToGrpcStatusTest, EveryCanonicalCodeKeepsItsMeaningAndMessage) {
  const std::pair<absl::Status, grpc::StatusCode> cases[] = {
      {absl::CancelledError("a"), grpc::StatusCode::CANCELLED},
      {absl::UnknownError("a"), grpc::StatusCode::UNKNOWN},
      {absl::InvalidArgumentError("a"), grpc::StatusCode::INVALID_ARGUMENT},
      {absl::DeadlineExceededError("a"), grpc::StatusCode::DEADLINE_EXCEEDED},
      {absl::NotFoundError("a"), grpc::StatusCode::NOT_FOUND},
      {absl::AlreadyExistsError("a"), grpc::StatusCode::ALREADY_EXISTS},
      {absl::PermissionDeniedError("a"), grpc::StatusCode::PERMISSION_DENIED},
      {absl::ResourceExhaustedError("a"), grpc::StatusCode::RESOURCE_EXHAUSTED},
      {absl::FailedPreconditionError("a"), grpc::StatusCode::FAILED_PRECONDITION},
      {absl::AbortedError("a"), grpc::StatusCode::ABORTED},
      {absl::OutOfRangeError("a"), grpc::StatusCode::OUT_OF_RANGE},
      {absl::UnimplementedError("a"), grpc::StatusCode::UNIMPLEMENTED},
      {absl::InternalError("a"), grpc::StatusCode::INTERNAL},
      {absl::UnavailableError("a"), grpc::StatusCode::UNAVAILABLE},
      {absl::DataLossError("a"), grpc::StatusCode::DATA_LOSS},
      {absl::UnauthenticatedError("a"), grpc::StatusCode::UNAUTHENTICATED},
  };
  for (const auto& [status, expected] : cases) {
    const grpc::Status converted = ToGrpcStatus(status);
    EXPECT_EQ(converted.error_code(), expected) << status;
    EXPECT_EQ(converted.error_message(), "a") << status;
  }
}

TEST(ToGrpcStatusTest, UnknownFutureCodeBecomesUnknown) {
  const absl::Status odd(static_cast<absl::StatusCode>(42), "from the future");
  EXPECT_EQ(ToGrpcStatus(odd).error_code(), grpc::StatusCode::UNKNOWN);
  EXPECT_EQ(ToGrpcStatus(odd).error_message(), "from the future");
}

TEST(GuardRpcTest, PassesThroughTheBodysStatus) {
  const grpc::Status status = GuardRpc(
      "pmf.v1.X/Y", [] { return grpc::Status(grpc::StatusCode::NOT_FOUND, "no such track"); });
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(status.error_message(), "no such track");
}

TEST(GuardRpcTest, StandardExceptionBecomesInternalWithItsMessage) {
  const grpc::Status status =
      GuardRpc("pmf.v1.X/Y", []() -> grpc::Status { throw std::runtime_error("boom"); });
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_THAT(status.error_message(), HasSubstr("pmf.v1.X/Y"));
  EXPECT_THAT(status.error_message(), HasSubstr("boom"));
}

TEST(GuardRpcTest, AnyOtherThrowBecomesInternal) {
  const grpc::Status status = GuardRpc("pmf.v1.X/Y", []() -> grpc::Status { throw 42; });
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INTERNAL);
}

}  // namespace
}  // namespace pmf::server
