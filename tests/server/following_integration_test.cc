// PersonFollowing through the real in-process server with the real pose
// model: target models from a synthetic 360-degree turn of real clothing
// (tests/target_id/labels/appearances.txt), Identify among two people, models
// kept across a restart and deleted from disk, Follow on a real photo of the
// man whose shirt the model was built from, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/follow/follow_controller.h"
#include "pmf/v1/following.grpc.pb.h"
#include "synthetic_turn.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

namespace synthetic = target_id::synthetic;
using ::testing::HasSubstr;

std::string Png(const cv::Mat& bgr) {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", bgr, bytes);
  return {bytes.begin(), bytes.end()};
}

void SetDepth(const cv::Mat& depth_m, pmf::v1::DepthSource* out) {
  pmf::v1::DepthImage* depth = out->mutable_depth();
  depth->set_width(depth_m.cols);
  depth->set_height(depth_m.rows);
  depth->set_format(pmf::v1::DEPTH_FORMAT_FLOAT32_M);
  const cv::Mat packed = depth_m.clone();
  depth->set_data(reinterpret_cast<const char*>(packed.data), packed.total() * sizeof(float));
}

const synthetic::Appearance& AppearanceNamed(const std::vector<synthetic::Appearance>& all,
                                             const std::string& name) {
  for (const auto& appearance : all) {
    if (appearance.name == name) return appearance;
  }
  ADD_FAILURE() << "no appearance " << name << " in " << PMF_IDENTIFY_LABELS;
  return all.front();
}

class FollowingServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto appearances = synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir());
    ASSERT_TRUE(appearances.ok()) << appearances.status();
    appearances_ = *std::move(appearances);
    auto wall = synthetic::LoadBackground(core::DataDir() / "face-api" / "sample2.jpg", {640, 480});
    ASSERT_TRUE(wall.ok()) << wall.status();
    wall_ = *wall;
    auto started = StartRealModelServer();  // Follow finds people with the pose stage
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
  }

  std::unique_ptr<pmf::v1::PersonFollowing::Stub> Stub() const {
    return pmf::v1::PersonFollowing::NewStub(running_.channel);
  }

  // The turn of `appearance` as the robot would record it.
  grpc::Status CreateModel(const std::string& name, const synthetic::Appearance& appearance,
                           pmf::v1::TargetModel* model) {
    grpc::ClientContext context;
    auto writer = Stub()->CreateTargetModel(&context, model);
    const std::vector<target_id::TurnFrame> turn =
        synthetic::MakeTurn(appearance, wall_, /*frames=*/36, /*seed=*/7);
    for (std::size_t i = 0; i < turn.size(); ++i) {
      pmf::v1::TargetFrame frame;
      if (i == 0) frame.set_model_name(name);
      frame.mutable_image()->set_encoded(Png(turn[i].bgr));
      SetDepth(turn[i].depth_m, frame.mutable_depth());
      if (!writer->Write(frame)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  }

  // Two people side by side at 1.5 m, turned 20 degrees: `left`, `right`.
  pmf::v1::IdentifyRequest TwoPeople(const std::string& model_id, const synthetic::Appearance& left,
                                     const synthetic::Appearance& right) const {
    synthetic::View view;
    view.angle_deg = 20.0;
    view.distance_m = 1.5;
    const synthetic::SyntheticFrame a = synthetic::Render(left, wall_, view);
    const synthetic::SyntheticFrame b = synthetic::Render(right, wall_, view);
    cv::Mat bgr, depth;
    cv::hconcat(a.bgr, b.bgr, bgr);
    cv::hconcat(a.depth_m, b.depth_m, depth);
    pmf::v1::IdentifyRequest request;
    request.set_model_id(model_id);
    request.mutable_image()->set_encoded(Png(bgr));
    SetDepth(depth, request.mutable_depth());
    for (const auto& [box, dx] : {std::pair{a.box, 0.0f}, std::pair{b.box, 640.0f}}) {
      pmf::v1::BoundingBox* out = request.add_candidates();
      out->set_x(box.x + dx);
      out->set_y(box.y);
      out->set_width(box.width);
      out->set_height(box.height);
    }
    return request;
  }

  grpc::Status Identify(const pmf::v1::IdentifyRequest& request,
                        pmf::v1::IdentifyResponse* response) const {
    grpc::ClientContext context;
    return Stub()->Identify(&context, request, response);
  }

  std::vector<synthetic::Appearance> appearances_;
  cv::Mat wall_;
  InProcessServer running_;
};

TEST_F(FollowingServerTest, ModelIdentifiesItsPersonAmongTwoAndSurvivesARestart) {
  const auto& hawaiian = AppearanceNamed(appearances_, "hawaiian");
  const auto& stripes = AppearanceNamed(appearances_, "stripes");
  pmf::v1::TargetModel model;
  const grpc::Status created = CreateModel("man in the Hawaiian shirt", hawaiian, &model);
  ASSERT_TRUE(created.ok()) << created.error_message();
  EXPECT_EQ(model.name(), "man in the Hawaiian shirt");
  EXPECT_EQ(model.num_frames_received(), 36);
  EXPECT_GE(model.num_model_images(), 10) << "the back has no print: fewer than 30 kept";
  EXPECT_LE(model.num_model_images(), 30);
  EXPECT_EQ(model.num_representatives(), 6);

  for (const bool target_left : {true, false}) {
    pmf::v1::IdentifyResponse response;
    const auto request = target_left ? TwoPeople(model.model_id(), hawaiian, stripes)
                                     : TwoPeople(model.model_id(), stripes, hawaiian);
    const grpc::Status status = Identify(request, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(response.scores_size(), 2);
    const int target = target_left ? 0 : 1;
    EXPECT_EQ(response.target_index(), target);
    EXPECT_GE(response.scores(target).score(), 1.0);
    EXPECT_LT(response.scores(1 - target).score(), 1.0);
    EXPECT_NEAR(response.scores(target).distance(), 1.5, 0.15);
    EXPECT_GT(response.scores(target).threshold(), 0.0);
    std::printf("target %s: scores %.2f (%d matches / %.1f) and %.2f\n",
                target_left ? "left" : "right", response.scores(0).score(),
                response.scores(0).matches(), response.scores(0).threshold(),
                response.scores(1).score());
  }

  // Restart on the same data dir: the model is listed and still works.
  auto restarted = StartRealModelServer(running_.ReleaseDataDir());
  ASSERT_TRUE(restarted.ok()) << restarted.status();
  running_ = *std::move(restarted);
  {
    grpc::ClientContext context;
    pmf::v1::ListTargetModelsResponse list;
    ASSERT_TRUE(Stub()->ListTargetModels(&context, {}, &list).ok());
    ASSERT_EQ(list.models_size(), 1);
    EXPECT_EQ(list.models(0).model_id(), model.model_id());
    EXPECT_EQ(list.models(0).num_model_images(), model.num_model_images());
    pmf::v1::IdentifyResponse response;
    ASSERT_TRUE(Identify(TwoPeople(model.model_id(), stripes, hawaiian), &response).ok());
    EXPECT_EQ(response.target_index(), 1);
  }

  // Delete: nothing of it is left on disk, and it is unknown from then on.
  {
    grpc::ClientContext context;
    pmf::v1::DeleteTargetModelRequest request;
    request.set_model_id(model.model_id());
    pmf::v1::DeleteTargetModelResponse response;
    ASSERT_TRUE(Stub()->DeleteTargetModel(&context, request, &response).ok());
  }
  for (const auto& entry : std::filesystem::directory_iterator(running_.data_dir / "targets")) {
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(HasSubstr(model.model_id())));
  }
  pmf::v1::IdentifyResponse response;
  EXPECT_EQ(Identify(TwoPeople(model.model_id(), stripes, hawaiian), &response).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

// Depth for a real photo: each person's box at its distance, the rest 5 m.
cv::Mat DepthOfPeople(cv::Size size, const std::vector<std::pair<cv::Rect, float>>& people) {
  cv::Mat depth(size, CV_32F, cv::Scalar(5.0f));
  for (const auto& [box, distance_m] : people) {
    depth(box & cv::Rect({0, 0}, size)).setTo(distance_m);
  }
  return depth;
}

pmf::v1::FollowFrame FollowFrameOf(const cv::Mat& bgr, const cv::Mat& depth, double time_s) {
  pmf::v1::FollowFrame frame;
  frame.mutable_image()->set_encoded(Png(bgr));
  SetDepth(depth, frame.mutable_depth());
  *frame.mutable_timestamp() = google::protobuf::util::TimeUtil::MillisecondsToTimestamp(
      static_cast<std::int64_t>(1.7e12 + 1000 * time_s));
  return frame;  // odometry: the robot has not moved (all zero)
}

// basketball1.png (labels: appearances.txt "hawaiian"): two men; the one on
// the right wears the floral shirt the model was built from. He is found,
// placed at the depth given to his box, and followed within the limits;
// when he is gone (messi5.jpg: one other man) the target is predicted, then
// lost, and the robot comes to a stop.
TEST_F(FollowingServerTest, FollowsTheManInTheFloralShirtThenStopsWhenHeIsGone) {
  pmf::v1::TargetModel model;
  ASSERT_TRUE(CreateModel("floral shirt", AppearanceNamed(appearances_, "hawaiian"), &model).ok());
  const cv::Mat photo = cv::imread((core::DataDir() / "opencv" / "basketball1.png").string());
  const cv::Mat other = cv::imread((core::DataDir() / "opencv" / "messi5.jpg").string());
  ASSERT_FALSE(photo.empty());
  ASSERT_FALSE(other.empty());
  // The man's box as the pose stage finds it: the one around the labelled crop's centre.
  pmf::v1::AnalyzeRequest analyze;
  analyze.set_image(Png(photo));
  analyze.add_features(pmf::v1::FEATURE_KEYPOINTS);
  pmf::v1::AnalyzeResponse people;
  ASSERT_TRUE(Analyze(running_, analyze, &people).ok());
  std::vector<std::pair<cv::Rect, float>> depths;
  const cv::Point2f shirt(470 + 85, 140 + 170);  // labels: crop 470 140 170 340
  bool found = false;
  for (const auto& person : people.people()) {
    const cv::Rect box(static_cast<int>(person.bbox().x()), static_cast<int>(person.bbox().y()),
                       static_cast<int>(person.bbox().width()),
                       static_cast<int>(person.bbox().height()));
    const bool is_him = box.contains(cv::Point(shirt));
    found = found || is_him;
    depths.push_back({box, is_him ? 2.0f : 3.0f});
  }
  ASSERT_TRUE(found) << people.people_size() << " people, none around the floral shirt";
  const cv::Mat depth = DepthOfPeople(photo.size(), depths);

  grpc::ClientContext context;
  auto stream = Stub()->Follow(&context);
  constexpr double kCycleS = 0.5;  // paper 000: a 500 ms cycle
  const follow::FollowConfig limits;
  double time_s = 0, previous_linear = 0;
  int frame_index = 0;
  auto step = [&](const cv::Mat& bgr, const cv::Mat& depth_m) {
    pmf::v1::FollowFrame frame = FollowFrameOf(bgr, depth_m, time_s);
    if (frame_index++ == 0) frame.set_model_id(model.model_id());
    EXPECT_TRUE(stream->Write(frame));
    pmf::v1::FollowCommand command;
    EXPECT_TRUE(stream->Read(&command));
    EXPECT_LE(std::abs(command.command().linear()), limits.max_linear_mps + 1e-9);
    EXPECT_LE(std::abs(command.command().linear() - previous_linear),
              limits.max_linear_accel_mps2 * kCycleS + 1e-9);
    previous_linear = command.command().linear();
    std::printf("t %.1f s  %s  target (%.2f, %.2f) m  score %.2f  v %.2f m/s  w %.2f rad/s\n",
                time_s, pmf::v1::TargetState_Name(command.state()).c_str(),
                command.target_position().x(), command.target_position().y(), command.score(),
                command.command().linear(), command.command().angular());
    time_s += kCycleS;
    return command;
  };
  for (int i = 0; i < 6; ++i) {
    const pmf::v1::FollowCommand command = step(photo, depth);
    EXPECT_EQ(command.state(), pmf::v1::TARGET_STATE_FOUND) << "frame " << i;
    EXPECT_GE(command.score(), 1.0);
    EXPECT_NEAR(command.target_position().x(), 2.0, 0.1) << "depth of his box";
    EXPECT_LT(command.target_position().y(), 0.0) << "he stands right of the image centre";
    if (i > 0) {
      EXPECT_GT(command.command().linear(), 0.0) << "2 m away: drive towards him";
    }
  }
  std::vector<pmf::v1::TargetState> states;
  const cv::Mat other_depth = DepthOfPeople(other.size(), {});
  for (int i = 0; i < 20; ++i) states.push_back(step(other, other_depth).state());
  EXPECT_EQ(states.front(), pmf::v1::TARGET_STATE_PREDICTED);
  EXPECT_EQ(states.back(), pmf::v1::TARGET_STATE_LOST);
  EXPECT_EQ(previous_linear, 0.0) << "stopped after losing him";
  // A frame without a timestamp ends the stream with a status saying so.
  pmf::v1::FollowFrame bad = FollowFrameOf(photo, depth, time_s);
  bad.clear_timestamp();
  stream->Write(bad);
  stream->WritesDone();
  pmf::v1::FollowCommand ignored;
  EXPECT_FALSE(stream->Read(&ignored));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("timestamp"));
}

TEST_F(FollowingServerTest, BadModelsAndRequestsSayWhatIsWrong) {
  const auto& hawaiian = AppearanceNamed(appearances_, "hawaiian");
  pmf::v1::TargetModel model;
  EXPECT_EQ(CreateModel("", hawaiian, &model).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  {
    // Depth of another size than the image.
    grpc::ClientContext context;
    auto writer = Stub()->CreateTargetModel(&context, &model);
    pmf::v1::TargetFrame frame;
    frame.set_model_name("x");
    frame.mutable_image()->set_encoded(Png(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90))));
    SetDepth(cv::Mat(240, 320, CV_32F, cv::Scalar(1.0f)), frame.mutable_depth());
    writer->Write(frame);
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr("frame 0: depth.depth is 320x240"));
  }
  ASSERT_TRUE(CreateModel("stripes", AppearanceNamed(appearances_, "stripes"), &model).ok());
  pmf::v1::IdentifyRequest request = TwoPeople(model.model_id(), hawaiian, hawaiian);
  request.clear_candidates();
  pmf::v1::IdentifyResponse response;
  EXPECT_EQ(Identify(request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request = TwoPeople(model.model_id(), hawaiian, hawaiian);
  request.mutable_candidates(0)->set_x(1e9f);  // entirely outside the image
  EXPECT_EQ(Identify(request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request = TwoPeople(model.model_id(), hawaiian, hawaiian);
  request.mutable_depth()->mutable_depth()->set_data("short");
  const grpc::Status status = Identify(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("bytes"));
  // Still serving.
  ASSERT_TRUE(
      Identify(TwoPeople(model.model_id(), hawaiian, AppearanceNamed(appearances_, "stripes")),
               &response)
          .ok());
  EXPECT_EQ(response.target_index(), 1);
}

// following.max_identify_candidates bounds the boxes one Identify may bring;
// a request over it is refused before the model is even looked up.
TEST_F(FollowingServerTest, IdentifyRefusesMoreCandidatesThanTheConfigAllows) {
  ServerConfig config = RealPhotoConfig();
  config.following.max_identify_candidates = 1;
  auto limited = StartServer(config);
  ASSERT_TRUE(limited.ok()) << limited.status();
  const auto& hawaiian = AppearanceNamed(appearances_, "hawaiian");
  grpc::ClientContext context;
  pmf::v1::IdentifyResponse response;
  const grpc::Status status =
      pmf::v1::PersonFollowing::NewStub(limited->channel)
          ->Identify(&context, TwoPeople("any-model", hawaiian, hawaiian), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), HasSubstr("following.max_identify_candidates allows 1"));
}

// `request` with its candidates repeated up to `count` boxes.
pmf::v1::IdentifyRequest WithCandidates(pmf::v1::IdentifyRequest request, int count) {
  const int given = request.candidates_size();
  while (request.candidates_size() < count) {
    *request.add_candidates() = request.candidates(request.candidates_size() % given);
  }
  return request;
}

// limits.max_request_ms holds for Identify as for Analyze, and the identifier
// checks it before each candidate: 64 candidates (~1 s of SIFT here) stop
// early with RESOURCE_EXHAUSTED naming the limit, not after all of them.
TEST_F(FollowingServerTest, IdentifyStopsAtTheServersDeadline) {
  const auto& hawaiian = AppearanceNamed(appearances_, "hawaiian");
  const auto& stripes = AppearanceNamed(appearances_, "stripes");
  pmf::v1::TargetModel model;
  ASSERT_TRUE(CreateModel("floral shirt", hawaiian, &model).ok());
  ServerConfig config = RealPhotoConfig();
  config.max_request_ms = 150;  // [ms] far below 64 candidates' work
  auto limited = StartRealModelServer(running_.ReleaseDataDir(), config);
  ASSERT_TRUE(limited.ok()) << limited.status();
  running_ = *std::move(limited);

  const pmf::v1::IdentifyRequest request =
      WithCandidates(TwoPeople(model.model_id(), hawaiian, stripes), /*count=*/64);
  pmf::v1::IdentifyResponse response;
  const grpc::Status status = Identify(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("limits.max_request_ms"));
  // Usually among the candidates; on a busy machine the pose and clothing
  // stages that find the candidates' colours can use up the 150 ms first.
  if (status.error_message().find("identification stopped after") != std::string::npos) {
    EXPECT_THAT(status.error_message(), HasSubstr("of 64 candidates"));
  } else {
    EXPECT_THAT(status.error_message(), HasSubstr("ran out of time"));
  }
  EXPECT_EQ(response.scores_size(), 0);
}

// Identify takes one of the analysis slots Analyze takes: with one slot and
// no queue, an Analyze sent while an Identify runs is refused as busy.
TEST_F(FollowingServerTest, IdentifyTakesTheSlotAnAnalyzeWouldTake) {
  const auto& hawaiian = AppearanceNamed(appearances_, "hawaiian");
  const auto& stripes = AppearanceNamed(appearances_, "stripes");
  pmf::v1::TargetModel model;
  ASSERT_TRUE(CreateModel("floral shirt", hawaiian, &model).ok());
  ServerConfig config = RealPhotoConfig();
  config.max_concurrent_analyses = 1;
  config.max_queued_analyses = 0;
  auto limited = StartRealModelServer(running_.ReleaseDataDir(), config);
  ASSERT_TRUE(limited.ok()) << limited.status();
  running_ = *std::move(limited);

  const pmf::v1::IdentifyRequest request =
      WithCandidates(TwoPeople(model.model_id(), hawaiian, stripes), /*count=*/64);
  grpc::Status identified;
  std::thread identify([&] {
    pmf::v1::IdentifyResponse response;
    identified = Identify(request, &response);
  });
  // 64 candidates take ~1 s here: 300 ms in, the Identify holds the slot.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pmf::v1::AnalyzeRequest analyze;
  analyze.set_image(SyntheticJpeg());
  pmf::v1::AnalyzeResponse analyzed;
  const grpc::Status busy = Analyze(running_, analyze, &analyzed);
  identify.join();
  EXPECT_TRUE(identified.ok()) << identified.error_message();
  EXPECT_EQ(busy.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << busy.error_message();
  EXPECT_THAT(busy.error_message(), HasSubstr("server busy"));
}

}  // namespace
}  // namespace pmf::server::testing
