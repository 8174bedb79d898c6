// The identifier (paper 000 section 3.4.2, eq. 3) on synthetic turns of
// hand-made patterns: the right person wins among candidates, the memory of
// the previous frame's model image, and bad input.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "pmf/target_id/identifier.h"
#include "test_patterns.h"

namespace pmf::target_id {
namespace {

using synthetic::RenderPattern;
using synthetic::SmallModel;
using synthetic::SyntheticFrame;
using synthetic::View;

// Two people side by side at `distance_m`, facing `angle_deg`: the left
// wears pattern `left_seed`, the right `right_seed`.
struct TwoPeople {
  cv::Mat bgr, depth_m;
  std::vector<Candidate> candidates;
};

TwoPeople SideBySide(std::uint64_t left_seed, std::uint64_t right_seed, double angle_deg,
                     double distance_m) {
  View view;
  view.angle_deg = angle_deg;
  view.distance_m = distance_m;
  const SyntheticFrame left = RenderPattern(left_seed, view);
  const SyntheticFrame right = RenderPattern(right_seed, view);
  TwoPeople scene;
  // Left half of `left`'s frame next to the right half of `right`'s, each
  // person moved by a quarter of the width.
  const int width = left.bgr.cols, quarter = width / 4;
  const cv::Matx23d to_left(1, 0, -quarter, 0, 1, 0), to_right(1, 0, quarter, 0, 1, 0);
  cv::Mat l_bgr, l_depth, r_bgr, r_depth;
  cv::warpAffine(left.bgr, l_bgr, to_left, left.bgr.size());
  cv::warpAffine(left.depth_m, l_depth, to_left, left.bgr.size(), cv::INTER_NEAREST);
  cv::warpAffine(right.bgr, r_bgr, to_right, right.bgr.size());
  cv::warpAffine(right.depth_m, r_depth, to_right, right.bgr.size(), cv::INTER_NEAREST);
  scene.bgr = l_bgr.clone();
  scene.depth_m = l_depth.clone();
  r_bgr.colRange(width / 2, width).copyTo(scene.bgr.colRange(width / 2, width));
  r_depth.colRange(width / 2, width).copyTo(scene.depth_m.colRange(width / 2, width));
  core::Box lb = left.box, rb = right.box;
  lb.x -= quarter;
  rb.x += quarter;
  scene.candidates = {{lb, distance_m}, {rb, distance_m}};
  return scene;
}

class IdentifierTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = SmallModel(/*seed=*/1); }
  static std::shared_ptr<const AppearanceModel> model_;
};
std::shared_ptr<const AppearanceModel> IdentifierTest::model_;

TEST_F(IdentifierTest, RightPersonWinsAmongCandidates) {
  ASSERT_NE(model_, nullptr);
  for (double distance_m : {1.0, 1.5, 2.0}) {
    for (bool target_left : {true, false}) {
      const TwoPeople scene =
          target_left ? SideBySide(1, 2, 10.0, distance_m) : SideBySide(3, 1, 10.0, distance_m);
      Identifier identifier(model_);
      auto result = identifier.Identify(scene.bgr, scene.depth_m, scene.candidates);
      ASSERT_TRUE(result.ok()) << result.status();
      ASSERT_EQ(result->scores.size(), 2u);
      const int target = target_left ? 0 : 1;
      EXPECT_EQ(result->target, target) << distance_m << " m";
      EXPECT_GE(result->scores[target].score, 1.0);
      EXPECT_LT(result->scores[1 - target].score, 1.0);
      EXPECT_GE(result->scores[target].model_image, 0);
    }
  }
}

TEST_F(IdentifierTest, StrangersAreNotTheTarget) {
  ASSERT_NE(model_, nullptr);
  const TwoPeople scene = SideBySide(4, 5, 0.0, 1.5);
  Identifier identifier(model_);
  auto result = identifier.Identify(scene.bgr, scene.depth_m, scene.candidates);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->target, -1);
  EXPECT_EQ(identifier.previous_model_image(), -1);
}

TEST_F(IdentifierTest, AfterAMatchOnlyThreeModelImagesAreTried) {
  ASSERT_NE(model_, nullptr);
  const int reps = static_cast<int>(model_->representatives().size());
  Identifier identifier(model_);
  View view;
  view.distance_m = 1.5;
  const auto frame = [&](double angle) {
    view.angle_deg = angle;
    return RenderPattern(/*seed=*/1, view);
  };
  SyntheticFrame f = frame(5.0);
  std::vector<Candidate> one = {{f.box, 1.5}};
  auto first = identifier.Identify(f.bgr, f.depth_m, one);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_EQ(first->target, 0);
  // No memory yet: the representatives, then the best one's two neighbours
  // (fewer when a neighbour is a representative too).
  ASSERT_GT(reps, 3);
  EXPECT_GE(first->model_images_tried, reps);
  EXPECT_LE(first->model_images_tried, reps + 2);
  EXPECT_EQ(identifier.previous_model_image(), first->scores[0].model_image);

  f = frame(15.0);
  one = {{f.box, 1.5}};
  auto second = identifier.Identify(f.bgr, f.depth_m, one);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->target, 0);
  EXPECT_EQ(second->model_images_tried, 3);
  EXPECT_EQ(second->scores[0].model_images_tried, 3);

  // The target turns away: nobody matches, the next frame searches anew.
  f = frame(180.0);
  one = {{f.box, 1.5}};
  auto away = identifier.Identify(f.bgr, f.depth_m, one);
  ASSERT_TRUE(away.ok());
  EXPECT_EQ(away->target, -1);
  EXPECT_EQ(away->model_images_tried, 3);
  EXPECT_EQ(identifier.previous_model_image(), -1);
  f = frame(0.0);
  one = {{f.box, 1.5}};
  auto again = identifier.Identify(f.bgr, f.depth_m, one);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->target, 0);
  EXPECT_GE(again->model_images_tried, reps);
}

TEST_F(IdentifierTest, ResetAndNoMemorySearchTheRepresentatives) {
  ASSERT_NE(model_, nullptr);
  const int reps = static_cast<int>(model_->representatives().size());
  View view;
  const SyntheticFrame f = RenderPattern(/*seed=*/1, view);
  const std::vector<Candidate> one = {{f.box, 1.0}};
  Identifier identifier(model_);
  ASSERT_EQ(identifier.Identify(f.bgr, f.depth_m, one)->target, 0);
  identifier.Reset();
  EXPECT_EQ(identifier.previous_model_image(), -1);
  EXPECT_GE(identifier.Identify(f.bgr, f.depth_m, one)->model_images_tried, reps);

  Identifier forgetful(model_, IdentifierConfig{.use_memory = false});
  for (int i = 0; i < 2; ++i) {
    auto result = forgetful.Identify(f.bgr, f.depth_m, one);
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result->target, 0);
    EXPECT_GE(result->model_images_tried, reps);
  }
}

TEST_F(IdentifierTest, WithoutNeighboursExactlyTheRepresentativesThenOneImage) {
  ASSERT_NE(model_, nullptr);
  View view;
  const SyntheticFrame f = RenderPattern(/*seed=*/1, view);
  const std::vector<Candidate> two = {{f.box, 1.0}, {f.box, 1.0}};
  Identifier identifier(model_, IdentifierConfig{.neighbours = 0});
  auto first = identifier.Identify(f.bgr, f.depth_m, two);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->target, 0);  // equal scores: the first candidate
  const int reps = static_cast<int>(model_->representatives().size());
  EXPECT_EQ(first->scores[0].model_images_tried, reps);
  EXPECT_EQ(first->model_images_tried, 2 * reps);
  auto second = identifier.Identify(f.bgr, f.depth_m, two);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->model_images_tried, 2);  // the remembered image, per candidate
  EXPECT_EQ(second->scores[1].model_image, first->scores[0].model_image);
}

TEST_F(IdentifierTest, WorksWithoutDepthAndWithBoxesPartlyOutside) {
  ASSERT_NE(model_, nullptr);
  View view;
  const SyntheticFrame f = RenderPattern(/*seed=*/1, view);
  Identifier identifier(model_, IdentifierConfig{.use_memory = false});
  const std::vector<Candidate> one = {{f.box, 1.0}};
  auto no_depth = identifier.Identify(f.bgr, cv::Mat(), one);
  ASSERT_TRUE(no_depth.ok()) << no_depth.status();
  EXPECT_EQ(no_depth->target, 0);
  core::Box wide = f.box;
  wide.x = -50.0f;
  wide.width += 50.0f + f.box.x;  // same right edge, left edge off the image
  const std::vector<Candidate> clipped = {{wide, 1.0}};
  auto result = identifier.Identify(f.bgr, f.depth_m, clipped);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->target, 0);
  auto empty = identifier.Identify(f.bgr, f.depth_m, {});
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->scores.empty());
  EXPECT_EQ(empty->target, -1);
}

TEST_F(IdentifierTest, GreyFramesAndTinyBoxes) {
  ASSERT_NE(model_, nullptr);
  const SyntheticFrame f = RenderPattern(/*seed=*/1, View{});
  cv::Mat gray;
  cv::cvtColor(f.bgr, gray, cv::COLOR_BGR2GRAY);
  Identifier identifier(model_, IdentifierConfig{.use_memory = false});
  const std::vector<Candidate> one = {{f.box, 1.0}};
  auto grey = identifier.Identify(gray, f.depth_m, one);
  ASSERT_TRUE(grey.ok()) << grey.status();
  EXPECT_EQ(grey->target, 0);
  // A box of a pixel or a sliver: no features, score 0, no error.
  for (const core::Box& box :
       {core::Box{200, 150, 1, 1}, core::Box{10, 10, 300, 1}, core::Box{399.5f, 299.5f, 10, 10}}) {
    const std::vector<Candidate> tiny = {{box, 1.0}};
    auto result = identifier.Identify(f.bgr, f.depth_m, tiny);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_EQ(result->scores[0].score, 0.0);
    EXPECT_EQ(result->target, -1);
  }
}

TEST_F(IdentifierTest, BadInputIsInvalidArgumentAndKeepsTheMemory) {
  ASSERT_NE(model_, nullptr);
  View view;
  const SyntheticFrame f = RenderPattern(/*seed=*/1, view);
  Identifier identifier(model_);
  const std::vector<Candidate> good = {{f.box, 1.0}};
  ASSERT_EQ(identifier.Identify(f.bgr, f.depth_m, good)->target, 0);
  const int remembered = identifier.previous_model_image();
  const auto code = [&](const cv::Mat& bgr, const cv::Mat& depth, std::vector<Candidate> c) {
    return identifier.Identify(bgr, depth, c).status().code();
  };
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  EXPECT_EQ(code(cv::Mat(), cv::Mat(), good), kInvalid);
  EXPECT_EQ(code(cv::Mat(), cv::Mat(), {}), kInvalid);  // even without candidates
  EXPECT_EQ(code(cv::Mat(300, 400, CV_32FC3), cv::Mat(), good), kInvalid);
  EXPECT_EQ(code(f.bgr, cv::Mat(10, 10, CV_32F), good), kInvalid);
  EXPECT_EQ(code(f.bgr, cv::Mat(300, 400, CV_16U), good), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{{500, 400, 40, 40}, 1.0}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{{-90, 10, 40, 40}, 1.0}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{{10, 10, -4, 40}, 1.0}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{{10, 10, 0, 40}, 1.0}}), kInvalid);  // no area
  EXPECT_EQ(code(f.bgr, f.depth_m, {{{std::nanf(""), 10, 40, 40}, 1.0}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{f.box, std::nan("")}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{f.box, 0.0}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {{f.box, INFINITY}}), kInvalid);
  EXPECT_EQ(code(f.bgr, f.depth_m, {good[0], {{10, 10, 40, 40}, -1.0}}), kInvalid);
  auto status = identifier.Identify(f.bgr, f.depth_m, {{good[0], {{500, 400, 40, 40}, 1.0}}});
  EXPECT_NE(status.status().message().find("candidate 1"), std::string::npos) << status.status();
  EXPECT_EQ(identifier.previous_model_image(), remembered);
}

// Identify asks `should_stop` before each candidate: the caller's deadline
// ends the call between candidates, not after all of them.
TEST_F(IdentifierTest, ShouldStopEndsTheCallBeforeTheNextCandidate) {
  ASSERT_NE(model_, nullptr);
  const TwoPeople scene = SideBySide(1, 2, /*angle_deg=*/10.0, /*distance_m=*/1.5);
  Identifier identifier(model_);
  int asked = 0;
  auto stopped = identifier.Identify(scene.bgr, scene.depth_m, scene.candidates, [&] {
    return ++asked > 1;  // the first candidate is scored, the second is not
  });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kDeadlineExceeded) << stopped.status();
  EXPECT_EQ(asked, 2);
  EXPECT_NE(stopped.status().message().find("after 1 of 2 candidates"), std::string::npos)
      << stopped.status();
  EXPECT_EQ(identifier.previous_model_image(), -1) << "a stopped call changes no memory";
  auto never =
      identifier.Identify(scene.bgr, scene.depth_m, scene.candidates, [] { return false; });
  ASSERT_TRUE(never.ok()) << never.status();
  EXPECT_EQ(never->target, 0);
}

TEST(IdentifierNoModelTest, FailedPrecondition) {
  Identifier identifier(nullptr);
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0));
  EXPECT_EQ(identifier.Identify(image, {}, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  Identifier empty(std::make_shared<const AppearanceModel>());
  EXPECT_EQ(empty.Identify(image, {}, {}).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(IdentifierConfigTest, Validate) {
  EXPECT_TRUE(IdentifierConfig{}.Validate().ok());
  EXPECT_EQ(IdentifierConfig{}.neighbours, 1);
  EXPECT_FALSE(IdentifierConfig{.neighbours = -1}.Validate().ok());
  EXPECT_FALSE(IdentifierConfig{.neighbours = 1000}.Validate().ok());
}

}  // namespace
}  // namespace pmf::target_id
