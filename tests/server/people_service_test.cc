// The real server in-process, without the pose model: request validation,
// decoding limits, health, reflection and UNIMPLEMENTED RPCs do not need it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <grpcpp/generic/generic_stub.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pmf/v1/following.grpc.pb.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;
using ServingStatus = grpc::health::v1::HealthCheckResponse;

class ModelLessServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config;
    config.max_message_bytes = kTestMaxMessageBytes;
    config.image_limits.max_encoded_bytes = kTestMaxMessageBytes;
    config.pipeline.pose.model_path = "/nonexistent/movenet_multipose_lightning.onnx";
    auto started = StartServer(config);
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
  }

  InProcessServer running_;
};

TEST_F(ModelLessServerTest, StartsWithoutTheModelAndCreatesTheDataDir) {
  EXPECT_GT(running_.server->port(), 0);
  EXPECT_TRUE(std::filesystem::is_directory(running_.data_dir));
  EXPECT_EQ(running_.server->pipeline_status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(ModelLessServerTest, HealthSaysServerUpButPeopleServiceNotServing) {
  grpc::Status status;
  EXPECT_EQ(HealthOf(running_, "", &status), ServingStatus::SERVING);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(HealthOf(running_, "pmf.v1.PeopleManagement", &status), ServingStatus::NOT_SERVING);
  EXPECT_TRUE(status.ok()) << status.error_message();
  HealthOf(running_, "no.such.Service", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ModelLessServerTest, ValidImageGetsFailedPreconditionNamingTheModel) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(SyntheticJpeg());
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("scripts/setup"));
}

TEST_F(ModelLessServerTest, HostileInputsGetTheirStatusCodes) {
  ExpectHostileCodes(running_);
  grpc::Status status;
  EXPECT_EQ(HealthOf(running_, "", &status), ServingStatus::SERVING) << "server died";
}

TEST_F(ModelLessServerTest, MessagesAreActionable) {
  pmf::v1::AnalyzeRequest request;
  pmf::v1::AnalyzeResponse response;
  EXPECT_THAT(Analyze(running_, request, &response).error_message(), HasSubstr("`raw`"));
  request.set_image(HandBuiltPng(200000, 200000, ""));
  EXPECT_THAT(Analyze(running_, request, &response).error_message(), HasSubstr("200000x200000"));
  request.mutable_raw()->set_width(2);
  request.mutable_raw()->set_height(2);
  request.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_BGRA8);
  request.mutable_raw()->set_data("12345");
  EXPECT_THAT(Analyze(running_, request, &response).error_message(),
              HasSubstr("needs 16 bytes, got 5"));
}

TEST_F(ModelLessServerTest, LearnFaceSaysWhatIsMissing) {
  auto stub = running_.People();
  {
    grpc::ClientContext context;
    pmf::v1::FaceIdentity response;
    const grpc::Status status = stub->LearnFace(&context, pmf::v1::LearnFaceRequest(), &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("name"));
  }
  {
    // A valid request, but this server has no pose model: FAILED_PRECONDITION.
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(90, 120, 150)), jpeg);
    pmf::v1::LearnFaceRequest request;
    request.set_name("Ada");
    request.mutable_image()->set_encoded(std::string(jpeg.begin(), jpeg.end()));
    grpc::ClientContext context;
    pmf::v1::FaceIdentity response;
    const grpc::Status status = stub->LearnFace(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_THAT(status.error_message(), HasSubstr("pipeline did not load"));
  }
}

TEST_F(ModelLessServerTest, TrackerQueriesNameWhatIsMissing) {
  auto stub = running_.People();
  {
    grpc::ClientContext context;
    pmf::v1::ListTrackedPeopleResponse response;
    const grpc::Status status =
        stub->ListTrackedPeople(&context, pmf::v1::ListTrackedPeopleRequest(), &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("stream_id is required"));
  }
  {
    grpc::ClientContext context;
    pmf::v1::DescribePersonRequest request;
    request.set_stream_id("kitchen");
    request.set_track_id("t");
    pmf::v1::DescribePersonResponse response;
    const grpc::Status status = stub->DescribePerson(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(status.error_message(), HasSubstr("kitchen"));
  }
  {
    grpc::ClientContext context;
    pmf::v1::SetTrackRoleRequest request;
    request.set_stream_id("kitchen");
    request.set_track_id("t");
    pmf::v1::TrackedPerson response;
    EXPECT_EQ(stub->SetTrackRole(&context, request, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT)
        << "TRACK_ROLE_UNSPECIFIED is refused before the stream is looked up";
  }
  {
    // A stream of frames on a server without the pose model: the first frame
    // ends the call with the model's FAILED_PRECONDITION.
    grpc::ClientContext context;
    auto stream = stub->StreamAnalyze(&context);
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(90, 120, 150)), jpeg);
    pmf::v1::AnalyzeRequest request;
    request.set_image(std::string(jpeg.begin(), jpeg.end()));
    ASSERT_TRUE(stream->Write(request));
    stream->WritesDone();
    pmf::v1::AnalyzeResponse response;
    EXPECT_FALSE(stream->Read(&response));
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
}

TEST_F(ModelLessServerTest, TrackingFeatureNeedsAStream) {
  pmf::v1::AnalyzeRequest request;
  request.set_image("not decoded: the request is refused first");
  request.add_features(pmf::v1::FEATURE_TRACKING);
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("stream_id"));
}

// Without the pose model Follow cannot find people, but the model RPCs
// still answer, with statuses that say what is wrong.
TEST_F(ModelLessServerTest, FollowingRpcsSayWhatIsWrong) {
  auto stub = pmf::v1::PersonFollowing::NewStub(running_.channel);
  {
    grpc::ClientContext context;
    pmf::v1::IdentifyRequest request;
    request.set_model_id("no-such-model");
    pmf::v1::IdentifyResponse response;
    const grpc::Status status = stub->Identify(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(status.error_message(), HasSubstr("no-such-model"));
  }
  {
    grpc::ClientContext context;
    pmf::v1::TargetModel model;
    auto writer = stub->CreateTargetModel(&context, &model);
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("no frames"));
  }
  {
    grpc::ClientContext context;
    auto stream = stub->Follow(&context);
    pmf::v1::FollowFrame frame;
    frame.set_model_id("no-such-model");
    EXPECT_TRUE(stream->Write(frame));
    stream->WritesDone();
    pmf::v1::FollowCommand command;
    EXPECT_FALSE(stream->Read(&command));
    const grpc::Status status = stream->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(status.error_message(), HasSubstr("frame 0"));
  }
  {
    grpc::ClientContext context;
    pmf::v1::ListTargetModelsResponse response;
    EXPECT_TRUE(stub->ListTargetModels(&context, {}, &response).ok());
    EXPECT_EQ(response.models_size(), 0);
  }
}

// A turn frame as a robot sends it: PNG colour and a UINT16_MM depth map,
// everything at `depth_mm` (1000: the foreground of a turn at 1 m).
pmf::v1::TargetFrame TurnFrameOf(const cv::Mat& bgr, std::uint16_t depth_mm) {
  pmf::v1::TargetFrame frame;
  std::vector<unsigned char> png;
  cv::imencode(".png", bgr, png);
  frame.mutable_image()->set_encoded(std::string(png.begin(), png.end()));
  pmf::v1::DepthImage* depth = frame.mutable_depth()->mutable_depth();
  depth->set_width(bgr.cols);
  depth->set_height(bgr.rows);
  depth->set_format(pmf::v1::DEPTH_FORMAT_UINT16_MM);
  const std::vector<std::uint16_t> mm(bgr.total(), depth_mm);
  depth->set_data(reinterpret_cast<const char*>(mm.data()), mm.size() * sizeof(std::uint16_t));
  return frame;
}

grpc::Status CreateTargetModel(pmf::v1::PersonFollowing::Stub& stub,
                               const std::vector<pmf::v1::TargetFrame>& frames,
                               pmf::v1::TargetModel* model) {
  grpc::ClientContext context;
  auto writer = stub.CreateTargetModel(&context, model);
  for (const pmf::v1::TargetFrame& frame : frames) {
    if (!writer->Write(frame)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

// following.max_turn_memory_mb = 16: a 640x480 frame's SIFT work alone is
// ~80 MB, so the turn is refused with the key named; the budget is given
// back, and a turn of small frames that fits is built right after.
TEST(TurnMemoryServerTest, TurnOverTheBudgetIsRefusedNamingTheKeyAndTheServerGoesOn) {
  ServerConfig config;
  config.max_message_bytes = kTestMaxMessageBytes;
  config.image_limits.max_encoded_bytes = kTestMaxMessageBytes;
  config.pipeline.pose.model_path = "/nonexistent/movenet_multipose_lightning.onnx";
  config.following.max_turn_memory_mb = 16;
  auto running = StartServer(config);
  ASSERT_TRUE(running.ok()) << running.status();
  auto stub = pmf::v1::PersonFollowing::NewStub(running->channel);

  cv::Mat large(480, 640, CV_8UC3);
  cv::randu(large, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<pmf::v1::TargetFrame> turn = {TurnFrameOf(large, /*depth_mm=*/1000)};
  turn[0].set_model_name("too large");
  pmf::v1::TargetModel model;
  const grpc::Status refused = CreateTargetModel(*stub, turn, &model);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.error_message(), HasSubstr("following.max_turn_memory_mb"));
  EXPECT_THAT(refused.error_message(), HasSubstr("frame 0"));

  // 160x120 frames of random 5-px blocks (SIFT finds corners on them): one
  // frame's work is ~5 MB, each keeps <= 81 KB of features, and the model
  // images' work at the end (~10 MB: the survival search's keypoint pool and
  // simulated views) fits the 16 MB the refused call gave back.
  turn.clear();
  for (int i = 0; i < 4; ++i) {
    cv::Mat blocks(24, 32, CV_8UC3);
    cv::randu(blocks, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::Mat small;
    cv::resize(blocks, small, {160, 120}, 0, 0, cv::INTER_NEAREST);
    turn.push_back(TurnFrameOf(small, /*depth_mm=*/1000));
  }
  turn[0].set_model_name("small");
  const grpc::Status built = CreateTargetModel(*stub, turn, &model);
  ASSERT_TRUE(built.ok()) << built.error_message();
  EXPECT_EQ(model.num_frames_received(), 4);
  EXPECT_GE(model.num_model_images(), 1);
  grpc::ClientContext context;
  pmf::v1::ListTargetModelsResponse list;
  ASSERT_TRUE(stub->ListTargetModels(&context, {}, &list).ok());
  ASSERT_EQ(list.models_size(), 1);
  EXPECT_EQ(list.models(0).name(), "small");
}

// Calls grpc.reflection.v1alpha.ServerReflection with a hand-encoded
// list_services request (field 7, empty string) and returns the raw reply.
std::string ListServicesViaReflection(const std::shared_ptr<grpc::Channel>& channel) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue queue;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto call = stub.PrepareCall(
      &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &queue);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&](int id) {
    return queue.Next(&tag, &ok) && tag == reinterpret_cast<void*>(id) && ok;
  };
  call->StartCall(reinterpret_cast<void*>(1));
  if (!step(1)) return "";
  grpc::Slice request_slice(std::string("\x3a\x00", 2));
  grpc::ByteBuffer request(&request_slice, 1);
  call->Write(request, reinterpret_cast<void*>(2));
  if (!step(2)) return "";
  call->WritesDone(reinterpret_cast<void*>(3));
  if (!step(3)) return "";
  grpc::ByteBuffer reply;
  call->Read(&reply, reinterpret_cast<void*>(4));
  if (!step(4)) return "";
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  queue.Next(&tag, &ok);
  std::vector<grpc::Slice> slices;
  if (!reply.Dump(&slices).ok()) return "";
  std::string bytes;
  for (const grpc::Slice& slice : slices) {
    bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  return bytes;
}

TEST_F(ModelLessServerTest, ReflectionListsBothServices) {
  const std::string reply = ListServicesViaReflection(running_.channel);
  EXPECT_THAT(reply, HasSubstr("pmf.v1.PeopleManagement"));
  EXPECT_THAT(reply, HasSubstr("pmf.v1.PersonFollowing"));
  EXPECT_THAT(reply, HasSubstr("grpc.health.v1.Health"));
}

TEST_F(ModelLessServerTest, ShutdownTurnsHealthOffAndIsIdempotent) {
  running_.server->Shutdown(std::chrono::milliseconds(500));
  running_.server->Shutdown(std::chrono::milliseconds(500));
  grpc::Status status;
  HealthOf(running_, "", &status);
  EXPECT_FALSE(status.ok());  // the port is closed
}

TEST(ServerStartTest, BadConfigIsRefused) {
  ServerConfig config;
  config.pipeline.pose.input_width = 100;  // not a multiple of 32
  EXPECT_EQ(StartServer(config).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ServerStartTest, UnusableAddressIsRefused) {
  ServerOptions options;
  options.listen_address = "256.1.1.1:1";
  options.data_dir = FreshDataDir();
  options.config.pipeline.pose.model_path = "/nonexistent.onnx";
  EXPECT_EQ(Server::Start(options).status().code(), absl::StatusCode::kUnavailable);
  std::filesystem::remove_all(options.data_dir);
}

TEST(ServerStartTest, DataDirThatIsAFileIsRefused) {
  const auto file = FreshDataDir();
  std::ofstream(file) << "not a directory";
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.data_dir = file;
  EXPECT_EQ(Server::Start(options).status().code(), absl::StatusCode::kFailedPrecondition);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace pmf::server::testing
