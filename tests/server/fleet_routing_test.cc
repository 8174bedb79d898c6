// The fleet's routing rule (server/stream_route.h, docs/fleet.md) on a real
// server with the real models, told it is one of a fleet
// (tracking.fleet_routing): a call naming a stream_id must carry it as the
// gRPC metadata pmf-stream-id, else FAILED_PRECONDITION saying what to send;
// the real `pmf video` CLI sends it. Photos: face-api's sample1.jpg (three
// women at a bar) and opencv's vtest.avi (pedestrians in a hall).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include <grpcpp/grpcpp.h>

#include "pmf/core/paths.h"
#include "tests/server/cli_process.h"
#include "tests/server/sample1.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

class FleetRoutingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config = RealPhotoConfig();
    config.tracking.fleet_routing = true;
    auto started = StartRealModelServer({}, config);
    ASSERT_TRUE(started.ok()) << started.status() << " (run scripts/setup)";
    server_ = *std::move(started);
    stub_ = server_.People();
    const cv::Mat sample1 = Sample1();
    ASSERT_FALSE(sample1.empty()) << "face-api/sample1.jpg missing: run scripts/setup";
    photo_ = JpegOf(sample1, 90);
  }

  // A context with a deadline and, unless empty, `route` as pmf-stream-id.
  static void Prepare(grpc::ClientContext& context, const std::string& route) {
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    if (!route.empty()) context.AddMetadata("pmf-stream-id", route);
  }

  grpc::Status AnalyzeOn(const std::string& stream_id, const std::string& route,
                         pmf::v1::AnalyzeResponse* response) {
    grpc::ClientContext context;
    Prepare(context, route);
    pmf::v1::AnalyzeRequest request;
    request.set_image(photo_);
    request.set_stream_id(stream_id);
    return stub_->Analyze(&context, request, response);
  }

  grpc::Status ListOn(const std::string& stream_id, const std::string& route,
                      pmf::v1::ListTrackedPeopleResponse* response) {
    grpc::ClientContext context;
    Prepare(context, route);
    pmf::v1::ListTrackedPeopleRequest request;
    request.set_stream_id(stream_id);
    return stub_->ListTrackedPeople(&context, request, response);
  }

  std::string Address() const { return "127.0.0.1:" + std::to_string(server_.server->port()); }

  InProcessServer server_;
  std::unique_ptr<pmf::v1::PeopleManagement::Stub> stub_;
  std::string photo_;
};

TEST_F(FleetRoutingTest, UnaryAnalyzeOnAStreamNeedsTheStreamIdAsMetadata) {
  pmf::v1::AnalyzeResponse response;
  const grpc::Status missing = AnalyzeOn("door-camera", /*route=*/"", &response);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(missing.error_message(),
              HasSubstr("must carry it as the gRPC metadata pmf-stream-id: \"door-camera\""));
  EXPECT_THAT(missing.error_message(), HasSubstr("the call has no pmf-stream-id"));

  const grpc::Status differs = AnalyzeOn("door-camera", /*route=*/"lobby-camera", &response);
  EXPECT_EQ(differs.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(differs.error_message(), HasSubstr("the call's pmf-stream-id is \"lobby-camera\""));

  const grpc::Status routed = AnalyzeOn("door-camera", /*route=*/"door-camera", &response);
  ASSERT_TRUE(routed.ok()) << routed.error_message();
  EXPECT_EQ(response.people_size(), 3) << "three women at the bar";
  EXPECT_EQ(response.stream_id(), "door-camera");
}

TEST_F(FleetRoutingTest, AnalyzeOfOnePhotoNeedsNoRoute) {
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = AnalyzeOn(/*stream_id=*/"", /*route=*/"", &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.people_size(), 3);
}

TEST_F(FleetRoutingTest, TrackerCallsNeedTheRouteToo) {
  pmf::v1::AnalyzeResponse analyzed;
  ASSERT_TRUE(AnalyzeOn("bar", "bar", &analyzed).ok());
  pmf::v1::ListTrackedPeopleResponse listed;
  const grpc::Status missing = ListOn("bar", /*route=*/"", &listed);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(missing.error_message(), HasSubstr("pmf-stream-id: \"bar\""));
  const grpc::Status routed = ListOn("bar", /*route=*/"bar", &listed);
  ASSERT_TRUE(routed.ok()) << routed.error_message();
  EXPECT_EQ(listed.people_size(), 3) << "the three women tracked by the Analyze above";
}

TEST_F(FleetRoutingTest, StreamFramesNamingAnotherStreamThanTheRouteAreRefused) {
  grpc::ClientContext context;
  Prepare(context, "hall");
  auto stream = stub_->StreamAnalyze(&context);
  pmf::v1::AnalyzeRequest frame;
  frame.set_image(photo_);
  frame.set_stream_id("hall");
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(stream->Write(frame) && stream->Read(&response));
  EXPECT_EQ(response.people_size(), 3);
  frame.set_stream_id("kitchen");
  stream->Write(frame);
  stream->WritesDone();
  while (stream->Read(&response)) {
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("the call's pmf-stream-id is \"hall\""));
}

TEST_F(FleetRoutingTest, StreamFramesWithoutAStreamIdUseTheCallsOwnStream) {
  grpc::ClientContext context;
  Prepare(context, /*route=*/"");
  auto stream = stub_->StreamAnalyze(&context);
  pmf::v1::AnalyzeRequest frame;
  frame.set_image(photo_);
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(stream->Write(frame) && stream->Read(&response));
  EXPECT_EQ(response.people_size(), 3);
  EXPECT_THAT(response.stream_id(), HasSubstr("stream-"));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

// The real CLI: `pmf video --stream-id` sends the route, so the fleet's
// server tracks the walkers, and a tracker query with the route finds them.
TEST_F(FleetRoutingTest, PmfVideoSendsTheStreamIdAsMetadata) {
  const std::string video = (core::DataDir() / "opencv" / "vtest.avi").string();
  const CliRun run =
      Pmf({"video", video, "--max-frames=5", "--stream-id=hall-camera", "--server=" + Address()});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("vtest.avi: 5 frames"));
  pmf::v1::ListTrackedPeopleResponse listed;
  const grpc::Status status = ListOn("hall-camera", "hall-camera", &listed);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(listed.people_size(), 0) << "the walkers of the first frames";
}

}  // namespace
}  // namespace pmf::server::testing
