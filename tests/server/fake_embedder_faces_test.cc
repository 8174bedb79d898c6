// The face RPCs through the real server and the real pose model, with a fake
// face embedder (tests/face/fake_face_embedder.h) in place of dlib's ResNet:
// the gallery, auto-learning, renaming and forgetting, without dlib's model
// files (their paths point nowhere here).
//
// Photo: face-api sample1.jpg, three women at a bar (tests/pose/labels/photos.txt).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "tests/face/fake_face_embedder.h"
#include "tests/server/sample1.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

class FakeEmbedderFacesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = Sample1();
    ASSERT_FALSE(photo_.empty()) << "face-api sample1.jpg missing: run scripts/setup";
    ServerConfig config = RealPhotoConfig();
    config.pipeline.face.embedder.landmarks_model_path = "/nonexistent/landmarks.dat";
    config.pipeline.face.embedder.embedding_model_path = "/nonexistent/resnet.dat";
    auto started = StartServer(config, {}, &face::testing::FakeFaceEmbedder::Make);
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
    ASSERT_TRUE(running_.server->pipeline_status().ok()) << running_.server->pipeline_status();
  }

  pmf::v1::AnalyzeResponse AnalyzePhoto() {
    pmf::v1::AnalyzeRequest request;
    request.set_image(JpegOf(photo_, 92));
    request.add_features(pmf::v1::FEATURE_FACE);
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status = Analyze(running_, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  std::vector<pmf::v1::FaceIdentity> ListFaces() {
    grpc::ClientContext context;
    pmf::v1::ListFacesResponse response;
    const grpc::Status status =
        running_.People()->ListFaces(&context, pmf::v1::ListFacesRequest(), &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return {response.faces().begin(), response.faces().end()};
  }

  cv::Mat photo_;
  InProcessServer running_;
};

TEST_F(FakeEmbedderFacesTest, ThreeStrangersAreLearnedOnceThenRenamedAndForgotten) {
  const pmf::v1::AnalyzeResponse first = AnalyzePhoto();
  ASSERT_EQ(first.people_size(), 3) << "three women at the bar";
  std::set<std::string> ids;
  for (const pmf::v1::Person& person : first.people()) {
    ASSERT_TRUE(person.has_face());
    EXPECT_TRUE(person.face().learned_now());
    ids.insert(person.face().identity_id());
  }
  EXPECT_EQ(ids.size(), 3u) << "three faces, three identities";
  bool fake_named = false;
  for (const auto& version : first.model_versions()) {
    fake_named |= version.version().find("fake face embedder") != std::string::npos;
  }
  EXPECT_TRUE(fake_named) << "model_versions names the embedder that ran";

  const pmf::v1::AnalyzeResponse second = AnalyzePhoto();
  ASSERT_EQ(second.people_size(), 3);
  for (const pmf::v1::Person& person : second.people()) {
    ASSERT_TRUE(person.has_face());
    EXPECT_FALSE(person.face().learned_now()) << "seen before";
    EXPECT_TRUE(ids.contains(person.face().identity_id()));
  }
  ASSERT_EQ(ListFaces().size(), 3u);

  const std::string ada = second.people(0).face().identity_id();
  {
    grpc::ClientContext context;
    pmf::v1::RenameFaceRequest request;
    request.set_identity_id(ada);
    request.set_name("Ada");
    pmf::v1::FaceIdentity renamed;
    ASSERT_TRUE(running_.People()->RenameFace(&context, request, &renamed).ok());
    EXPECT_EQ(renamed.name(), "Ada");
  }
  int named_ada = 0;
  const pmf::v1::AnalyzeResponse third = AnalyzePhoto();
  for (const pmf::v1::Person& person : third.people()) {
    if (person.face().name() != "Ada") continue;
    ++named_ada;
    EXPECT_EQ(person.face().identity_id(), ada);
  }
  EXPECT_EQ(named_ada, 1);

  grpc::ClientContext context;
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id(ada);
  pmf::v1::ForgetFaceResponse forgotten;
  ASSERT_TRUE(running_.People()->ForgetFace(&context, forget, &forgotten).ok());
  EXPECT_GE(forgotten.removed_embeddings(), 1);
  EXPECT_EQ(ListFaces().size(), 2u);
}

}  // namespace
}  // namespace pmf::server::testing
