// Every configurable limit, exceeded through the real server with the real
// models: the answer is RESOURCE_EXHAUSTED naming the config key to raise,
// and the server goes on serving. Photo: face-api sample1.jpg, three women at
// a bar (tests/pose/labels/photos.txt).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tests/server/sample1.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

class LimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = Sample1();
    ASSERT_FALSE(photo_.empty()) << "run scripts/setup";
    cv::resize(photo_, bar_640_, {640, 400}, 0, 0, cv::INTER_AREA);
  }

  void Start(const ServerConfig& config) {
    auto started = StartRealModelServer({}, config);
    ASSERT_TRUE(started.ok()) << started.status() << " (run scripts/setup)";
    running_ = *std::move(started);
  }

  grpc::Status AnalyzeBar(pmf::v1::AnalyzeResponse* response, const std::string& stream = "") {
    pmf::v1::AnalyzeRequest request;
    request.set_image(JpegOf(bar_640_, 90));
    request.set_stream_id(stream);
    return Analyze(running_, request, response);
  }

  grpc::Status Learn(const cv::Mat& face, const std::string& name) {
    pmf::v1::LearnFaceRequest request;
    request.mutable_image()->set_encoded(JpegOf(face, 92));
    request.set_name(name);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    pmf::v1::FaceIdentity identity;
    return running_.People()->LearnFace(&context, request, &identity);
  }

  // The server still answers a good request after a refused one.
  void ExpectStillServing() {
    grpc::Status status;
    EXPECT_EQ(HealthOf(running_, "", &status), grpc::health::v1::HealthCheckResponse::SERVING);
    EXPECT_TRUE(status.ok()) << status.error_message();
  }

  cv::Mat photo_, bar_640_;
  InProcessServer running_;
};

TEST_F(LimitsTest, DecodedPixels) {
  ServerConfig config = RealPhotoConfig();
  config.image_limits.max_pixels = 640 * 400 - 1;
  Start(config);
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = AnalyzeBar(&response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("limits.max_pixels"));
  ExpectStillServing();
}

TEST_F(LimitsTest, PeoplePerFrame) {
  ServerConfig config = RealPhotoConfig();
  Start(config);
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(AnalyzeBar(&response).ok());
  ASSERT_GE(response.people_size(), 2) << "the bar photo shows three women";

  config.pipeline.max_people_per_frame = 1;
  Start(config);
  const grpc::Status status = AnalyzeBar(&response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("limits.max_people_per_frame"));
  EXPECT_THAT(status.error_message(), HasSubstr("at most 1"));
  ExpectStillServing();
}

TEST_F(LimitsTest, Streams) {
  ServerConfig config = RealPhotoConfig();
  config.tracking.max_streams = 1;
  Start(config);
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(AnalyzeBar(&response, "door").ok());
  const grpc::Status status = AnalyzeBar(&response, "kitchen");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("tracking.max_streams"));
  EXPECT_TRUE(AnalyzeBar(&response, "door").ok()) << "the stream it has keeps working";
}

TEST_F(LimitsTest, GallerySize) {
  ServerConfig config = RealPhotoConfig();
  config.gallery.max_identities = 1;
  Start(config);
  ASSERT_TRUE(Learn(LeftWomanAlone(photo_), "Ada").ok());
  const grpc::Status status = Learn(MiddleWomanAlone(photo_), "Bea");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("faces.max_identities"));
  EXPECT_TRUE(Learn(LeftWomanAlone(photo_), "Ada").ok()) << "a known face still learns";

  // Full: the two strangers at the bar are not auto-learned, Ada is found.
  pmf::v1::AnalyzeRequest request;
  request.set_image(JpegOf(photo_, 90));
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(Analyze(running_, request, &response).ok());
  int named_ada = 0;
  for (const pmf::v1::Person& person : response.people()) {
    if (person.has_face() && !person.face().identity_id().empty()) {
      EXPECT_EQ(person.face().name(), "Ada");
      EXPECT_FALSE(person.face().learned_now());
      ++named_ada;
    }
  }
  EXPECT_EQ(named_ada, 1);
  pmf::v1::ListFacesResponse faces;
  grpc::ClientContext context;
  ASSERT_TRUE(running_.People()->ListFaces(&context, {}, &faces).ok());
  EXPECT_EQ(faces.faces_size(), 1);
}

TEST_F(LimitsTest, RequestDeadline) {
  ServerConfig config = RealPhotoConfig();
  // Shorter than any pose pass: the analysis stops after the pose stage.
  config.max_request_ms = 1;
  Start(config);
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = AnalyzeBar(&response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("limits.max_request_ms"));
  ExpectStillServing();
}

}  // namespace
}  // namespace pmf::server::testing
