// Follow needs the people's boxes only: FindPeople runs the pose stage and
// nothing else (no position, posture, gestures, colours, social cues or
// faces), with the real pose model on a real photo.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/following/follow_session.h"

namespace pmf::following {
namespace {

TEST(FindPeopleTest, RunsThePoseStageOnly) {
  auto pipeline = pipeline::Pipeline::Create(pipeline::PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  // basketball1.png: two men in a corridor (tests/pose/labels/photos.txt).
  const cv::Mat image = cv::imread((core::DataDir() / "opencv/basketball1.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";

  const auto analysis = FindPeople(**pipeline, image);
  ASSERT_TRUE(analysis.ok()) << analysis.status();
  std::vector<std::string> stages;
  for (const pipeline::StageTiming& timing : analysis->timings) stages.push_back(timing.stage);
  // The default Features run position ... social as well (pipeline_test.cc).
  EXPECT_THAT(stages, ::testing::ElementsAre("pose", "pose_small_people"));
  ASSERT_EQ(analysis->people.size(), 2u);
  for (const pipeline::PersonAnalysis& person : analysis->people) {
    EXPECT_GT(person.body.bbox.width, 0.0f);
    EXPECT_FALSE(person.position.has_value());
    EXPECT_FALSE(person.posture.has_value());
    EXPECT_FALSE(person.arms.has_value());
    EXPECT_FALSE(person.shirt.has_value());
    EXPECT_FALSE(person.trousers.has_value());
    EXPECT_FALSE(person.face.has_value());
    EXPECT_FALSE(person.stature.has_value());
    EXPECT_FALSE(person.attention.has_value());
  }

  const auto boxes = FindPeopleBoxes(**pipeline, image);
  ASSERT_TRUE(boxes.ok()) << boxes.status();
  ASSERT_EQ(boxes->size(), 2u);
  for (std::size_t i = 0; i < boxes->size(); ++i) {
    EXPECT_EQ((*boxes)[i].x, analysis->people[i].body.bbox.x);
    EXPECT_EQ((*boxes)[i].width, analysis->people[i].body.bbox.width);
  }
}

TEST(FindPeopleTest, PastItsDeadlineIsDeadlineExceeded) {
  auto pipeline = pipeline::Pipeline::Create(pipeline::PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  const cv::Mat image = cv::imread((core::DataDir() / "opencv/basketball1.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";
  const auto late = FindPeopleBoxes(**pipeline, image,
                                    std::chrono::steady_clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kDeadlineExceeded) << late.status();
}

}  // namespace
}  // namespace pmf::following
