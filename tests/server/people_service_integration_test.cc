// The real server in-process with the real pose model: hostile inputs get
// their exact status codes, then a real photo still comes back with people.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ServingStatus = grpc::health::v1::HealthCheckResponse;

std::filesystem::path ModelPath() { return core::ModelsDir() / "movenet_multipose_lightning.onnx"; }

// face-api's sample1.jpg shows 3 people (tests/pose/labels/photos.txt).
constexpr int kPeopleInPhoto = 3;
std::filesystem::path PhotoPath() { return core::DataDir() / "face-api" / "sample1.jpg"; }

class RealModelServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::is_regular_file(ModelPath()))
        << "pose model missing at " << ModelPath() << "; run scripts/setup to fetch and convert it";
    photo_ = ReadBytes(PhotoPath());
    ASSERT_FALSE(photo_.empty()) << "test photo missing at " << PhotoPath()
                                 << "; run scripts/setup";
    ServerConfig config;
    config.max_message_bytes = kTestMaxMessageBytes;
    config.image_limits.max_encoded_bytes = kTestMaxMessageBytes;
    config.pipeline.pose.model_path = ModelPath().string();
    auto started = StartServer(config);
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
    ASSERT_TRUE(running_.server->pipeline_status().ok()) << running_.server->pipeline_status();
  }

  std::string photo_;
  InProcessServer running_;
};

void ExpectPeopleInPhoto(const pmf::v1::AnalyzeResponse& response) {
  ASSERT_EQ(response.people_size(), kPeopleInPhoto);
  for (const pmf::v1::Person& person : response.people()) {
    ASSERT_EQ(person.keypoints_size(), 18);
    EXPECT_EQ(person.keypoints(0).name(), "nose");
    EXPECT_EQ(person.keypoints(17).name(), "neck");
    EXPECT_GT(person.score(), 0.0f);
    EXPECT_GT(person.bbox().width(), 0.0f);
    EXPECT_GT(person.bbox().height(), 0.0f);
    // The box lies in the image (pixels, origin top-left); 1 px of slack for rounding.
    EXPECT_GE(person.bbox().x(), -1.0f);
    EXPECT_LE(person.bbox().x() + person.bbox().width(), response.image_width() + 1.0f);
  }
}

TEST_F(RealModelServerTest, HealthIsServing) {
  grpc::Status status;
  EXPECT_EQ(HealthOf(running_, "", &status), ServingStatus::SERVING);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(HealthOf(running_, "pmf.v1.PeopleManagement", &status), ServingStatus::SERVING);
  EXPECT_TRUE(status.ok()) << status.error_message();
}

TEST_F(RealModelServerTest, HostileInputsThenARealPhoto) {
  ExpectHostileCodes(running_);

  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  request.set_stream_id("front-camera");
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
  ExpectPeopleInPhoto(response);

  const cv::Mat decoded = cv::imread(PhotoPath().string(), cv::IMREAD_COLOR);
  EXPECT_EQ(response.image_width(), decoded.cols);
  EXPECT_EQ(response.image_height(), decoded.rows);
  EXPECT_EQ(response.stream_id(), "front-camera");
  EXPECT_TRUE(response.has_timestamp());
  ASSERT_GE(response.timings_size(), 2);
  EXPECT_EQ(response.timings(0).stage(), "decode");
  EXPECT_EQ(response.timings(1).stage(), "pose");
  ASSERT_GE(response.model_versions_size(), 1);
  EXPECT_EQ(response.model_versions(0).name(), "pose");
}

TEST_F(RealModelServerTest, FeaturesPickTheStagesThatRun) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  request.add_features(pmf::v1::FEATURE_KEYPOINTS);
  request.add_features(pmf::v1::FEATURE_POSTURE);
  request.add_features(pmf::v1::FEATURE_FACE);
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ExpectPeopleInPhoto(response);
  for (const pmf::v1::Person& person : response.people()) {
    EXPECT_NE(person.posture(), pmf::v1::POSTURE_UNSPECIFIED);
    EXPECT_FALSE(person.has_position());
    EXPECT_FALSE(person.has_shirt());
    EXPECT_EQ(person.left_arm(), pmf::v1::GESTURE_UNSPECIFIED);
    EXPECT_TRUE(person.has_face());  // three women facing the camera
  }
  // Without FEATURE_FACE no face is looked at (nor learned).
  pmf::v1::AnalyzeRequest no_faces;
  no_faces.set_image(photo_);
  no_faces.add_features(pmf::v1::FEATURE_POSTURE);
  pmf::v1::AnalyzeResponse without;
  ASSERT_TRUE(Analyze(running_, no_faces, &without).ok());
  for (const pmf::v1::Person& person : without.people()) EXPECT_FALSE(person.has_face());
}

// The people of `response` from the image's left to its right.
std::vector<pmf::v1::Person> LeftToRight(const pmf::v1::AnalyzeResponse& response) {
  std::vector<pmf::v1::Person> people(response.people().begin(), response.people().end());
  std::sort(people.begin(), people.end(),
            [](const auto& a, const auto& b) { return a.bbox().x() < b.bbox().x(); });
  return people;
}

// sample1.jpg, labels in tests/pipeline/labels/people.txt: three women at a
// bar, the left one sitting (legs hidden) in a black top, the right one in a
// black uniform shirt.
TEST_F(RealModelServerTest, AllFeaturesByDefaultDescribeThePeople) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ExpectPeopleInPhoto(response);
  const std::vector<pmf::v1::Person> people = LeftToRight(response);
  for (const pmf::v1::Person& person : people) {
    ASSERT_TRUE(person.has_position());
    // A group shot at arm's length: between half a metre and a few metres.
    EXPECT_GT(person.position().distance(), 0.3);
    EXPECT_LT(person.position().distance(), 4.0);
    EXPECT_FALSE(person.position().reference_limb().empty());
    EXPECT_NE(person.left_arm(), pmf::v1::GESTURE_UNSPECIFIED);
    ASSERT_TRUE(person.has_shirt());
    ASSERT_GT(person.shirt().colors_size(), 0);
  }
  // Left of the photo: positive bearing (the robot's left), y > 0.
  EXPECT_GT(people.front().position().bearing(), 0.0);
  EXPECT_GT(people.front().position().y(), 0.0);
  EXPECT_LT(people.back().position().y(), 0.0);
  EXPECT_THAT(people.front().posture(),
              ::testing::AnyOf(pmf::v1::POSTURE_SITTING, pmf::v1::POSTURE_UNDEFINED));
  EXPECT_EQ(people.front().shirt().colors(0).family(), pmf::v1::COLOR_FAMILY_BLACK);
  EXPECT_EQ(people.back().shirt().colors(0).family(), pmf::v1::COLOR_FAMILY_BLACK);
  std::vector<std::string> stages;
  for (const auto& timing : response.timings()) stages.push_back(timing.stage());
  EXPECT_THAT(stages, ::testing::IsSupersetOf({"decode", "pose", "position", "posture", "gestures",
                                               "clothing", "social"}));
  // Social cues (tests/pipeline/labels/head_orientation.txt): the middle
  // woman's head is bowed, so she is not attending; both faces are big
  // enough for the face mesh, which gives their head angles. (The left woman
  // points at the camera by the labels, but the mesh puts her head ~30
  // degrees off it: one of half A's misses, docs/social.md.)
  ASSERT_TRUE(people.front().has_attention());
  EXPECT_EQ(people.front().attention().source(), pmf::v1::ATTENTION_SOURCE_FACE_MESH);
  EXPECT_GT(people.front().attention().off_camera_deg(), 0.0f);
  ASSERT_TRUE(people[1].has_attention());
  EXPECT_EQ(people[1].attention().source(), pmf::v1::ATTENTION_SOURCE_FACE_MESH);
  EXPECT_FALSE(people[1].attention().attending());
  EXPECT_LT(people[1].attention().pitch_deg(), -10.0f) << "her head is bowed";
}

// FEATURE_SOCIAL alone: attention and the posture-dependent height come
// without the other stages' fields; a bad camera height is refused.
TEST_F(RealModelServerTest, SocialCuesComeAloneAndABadCameraHeightIsRefused) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  request.add_features(pmf::v1::FEATURE_SOCIAL);
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(Analyze(running_, request, &response).ok());
  ExpectPeopleInPhoto(response);
  const std::vector<pmf::v1::Person> people = LeftToRight(response);
  for (const pmf::v1::Person& person : people) {
    EXPECT_TRUE(person.has_attention());
    EXPECT_EQ(person.posture(), pmf::v1::POSTURE_UNSPECIFIED) << "not asked for";
    EXPECT_FALSE(person.has_position());
  }
  // The left and middle women sit at a table that hides their legs: no
  // height rather than a guess (the right one leans, posture unknown).
  EXPECT_EQ(people[0].height(), 0.0f);
  EXPECT_EQ(people[1].height(), 0.0f);
  request.mutable_camera()->set_height_m(-1.0);
  const grpc::Status refused = Analyze(running_, request, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), ::testing::HasSubstr("camera.height_m"));
}

// CameraInfo.pitch_deg reaches the position stage; outside [-60, 60] it is
// refused. Every position says which estimates its distance combines.
TEST_F(RealModelServerTest, CameraPitchReachesThePositionAndABadPitchIsRefused) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  request.add_features(pmf::v1::FEATURE_POSITION);
  pmf::v1::AnalyzeResponse level;
  ASSERT_TRUE(Analyze(running_, request, &level).ok());
  ExpectPeopleInPhoto(level);
  for (const pmf::v1::Person& person : level.people()) {
    ASSERT_TRUE(person.has_position());
    EXPECT_NE(person.position().distance_source(), pmf::v1::DISTANCE_SOURCE_UNSPECIFIED);
    EXPECT_GT(person.position().distance_sd(), 0.0);
  }
  // Pitched 20 deg down, the same pixels are rays 20 deg lower: the people
  // sit below the level axis and their bearings and distances change.
  request.mutable_camera()->set_pitch_deg(20.0);
  pmf::v1::AnalyzeResponse pitched;
  ASSERT_TRUE(Analyze(running_, request, &pitched).ok());
  ASSERT_EQ(pitched.people_size(), level.people_size());
  bool changed = false;
  for (int i = 0; i < level.people_size(); ++i) {
    changed = changed || std::abs(pitched.people(i).position().distance() -
                                  level.people(i).position().distance()) > 0.01;
  }
  EXPECT_TRUE(changed);
  request.mutable_camera()->set_pitch_deg(61.0);
  const grpc::Status refused = Analyze(running_, request, &pitched);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), ::testing::HasSubstr("camera.pitch_deg"));
}

TEST_F(RealModelServerTest, UnknownCalibrationProfileIsNotFoundAndTheServerGoesOn) {
  pmf::v1::AnalyzeRequest request;
  request.set_image(photo_);
  request.mutable_camera()->set_calibration_profile("no-such-robot");
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running_, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("no-such-robot"));
  request.mutable_camera()->clear_calibration_profile();
  request.mutable_camera()->set_horizontal_fov_deg(90.0);
  pmf::v1::AnalyzeResponse wide;
  ASSERT_TRUE(Analyze(running_, request, &wide).ok());
  ExpectPeopleInPhoto(wide);
  // The same limbs seen through a wider lens (shorter focal length) are nearer.
  pmf::v1::AnalyzeRequest pepper;
  pepper.set_image(photo_);
  pmf::v1::AnalyzeResponse narrow;
  ASSERT_TRUE(Analyze(running_, pepper, &narrow).ok());
  double wide_sum = 0, narrow_sum = 0;
  for (const auto& p : wide.people()) wide_sum += p.position().x();
  for (const auto& p : narrow.people()) narrow_sum += p.position().x();
  EXPECT_LT(wide_sum, narrow_sum);
}

TEST_F(RealModelServerTest, RawPixelsGiveTheSamePeopleAsALosslessPng) {
  // 640 px wide (Pepper's frame width) keeps raw RGB under the test's message
  // limit; PNG is lossless, so both requests carry the same pixels.
  const cv::Mat photo = cv::imread(PhotoPath().string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty());
  cv::Mat bgr;
  cv::resize(photo, bgr, cv::Size(640, photo.rows * 640 / photo.cols), 0, 0, cv::INTER_AREA);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  pmf::v1::AnalyzeRequest raw_request;
  raw_request.mutable_raw()->set_width(rgb.cols);
  raw_request.mutable_raw()->set_height(rgb.rows);
  raw_request.mutable_raw()->set_pixel_format(pmf::v1::PIXEL_FORMAT_RGB8);
  raw_request.mutable_raw()->set_data(
      std::string(reinterpret_cast<const char*>(rgb.data), rgb.total() * rgb.elemSize()));
  pmf::v1::AnalyzeResponse raw_response;
  const grpc::Status raw_status = Analyze(running_, raw_request, &raw_response);
  ASSERT_TRUE(raw_status.ok()) << raw_status.error_message();
  ExpectPeopleInPhoto(raw_response);

  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", bgr, png));
  pmf::v1::AnalyzeRequest png_request;
  png_request.set_image(ToString(png));
  pmf::v1::AnalyzeResponse png_response;
  const grpc::Status png_status = Analyze(running_, png_request, &png_response);
  ASSERT_TRUE(png_status.ok()) << png_status.error_message();

  ASSERT_EQ(raw_response.people_size(), png_response.people_size());
  for (int i = 0; i < raw_response.people_size(); ++i) {
    for (int k = 0; k < 18; ++k) {
      EXPECT_NEAR(raw_response.people(i).keypoints(k).x(), png_response.people(i).keypoints(k).x(),
                  /*tolerance_px=*/0.01);
      EXPECT_NEAR(raw_response.people(i).keypoints(k).y(), png_response.people(i).keypoints(k).y(),
                  /*tolerance_px=*/0.01);
    }
  }
}

// `clients` threads each send `image` to Analyze at once; their statuses and
// people counts.
std::vector<grpc::Status> AnalyzeAtOnce(const InProcessServer& running, const std::string& image,
                                        int clients, std::vector<int>* people) {
  std::vector<grpc::Status> statuses(static_cast<std::size_t>(clients));
  people->assign(static_cast<std::size_t>(clients), 0);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    threads.emplace_back([&, i] {
      pmf::v1::AnalyzeRequest request;
      request.set_image(image);
      pmf::v1::AnalyzeResponse response;
      statuses[i] = Analyze(running, request, &response);
      (*people)[i] = response.people_size();
    });
  }
  for (std::thread& thread : threads) thread.join();
  return statuses;
}

TEST_F(RealModelServerTest, ConcurrentRequestsAllSucceed) {
  std::vector<int> people;
  const std::vector<grpc::Status> statuses = AnalyzeAtOnce(running_, photo_, 4, &people);
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    EXPECT_TRUE(statuses[i].ok()) << statuses[i].error_message();
    EXPECT_EQ(people[i], people[0]);
  }
}

// One analysis slot: twelve clients at once are all answered when eleven may
// queue, and with no queue the extra ones are refused with a reason while
// the server goes on serving.
TEST_F(RealModelServerTest, ABurstWaitsInTheQueueOrIsRefusedWithAReason) {
  auto burst = [&](int max_queued) {
    ServerConfig config;
    config.max_message_bytes = kTestMaxMessageBytes;
    config.image_limits.max_encoded_bytes = kTestMaxMessageBytes;
    config.max_concurrent_analyses = 1;
    config.max_queued_analyses = max_queued;
    config.max_queue_wait_ms = 60'000;
    auto started = StartServer(config);
    EXPECT_TRUE(started.ok()) << started.status();
    std::vector<int> people;
    const std::vector<grpc::Status> statuses = AnalyzeAtOnce(*started, photo_, 12, &people);
    int ok = 0;
    for (const grpc::Status& status : statuses) {
      if (status.ok()) {
        ++ok;
      } else {
        EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
        EXPECT_THAT(status.error_message(), ::testing::HasSubstr("server busy"));
      }
    }
    pmf::v1::AnalyzeRequest after;
    after.set_image(photo_);
    pmf::v1::AnalyzeResponse response;
    EXPECT_TRUE(Analyze(*started, after, &response).ok()) << "the server goes on";
    return ok;
  };
  EXPECT_EQ(burst(/*max_queued=*/11), 12);
  const int without_queue = burst(/*max_queued=*/0);
  EXPECT_GE(without_queue, 1);
  EXPECT_LT(without_queue, 12);
}

}  // namespace
}  // namespace pmf::server::testing
