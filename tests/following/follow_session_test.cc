// Follow needs the people's boxes and clothing colours only: FindPeople runs
// the pose and clothing stages and nothing else (no position, posture,
// gestures, social cues or faces), with the real pose model on a real photo.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/following/clothing.h"

namespace pmf::following {
namespace {

// basketball1.png (Debian opencv-doc): two men, both seen head to knee.
TEST(FindPeopleTest, RunsThePoseAndClothingStagesOnly) {
  auto pipeline = pipeline::Pipeline::Create(pipeline::PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  const cv::Mat image = cv::imread((core::DataDir() / "opencv/basketball1.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";

  pipeline::AnalyzeOptions options;
  options.features = FollowingFeatures();
  const auto analysis = (*pipeline)->Analyze(image, options);
  ASSERT_TRUE(analysis.ok()) << analysis.status();
  std::vector<std::string> stages;
  for (const pipeline::StageTiming& timing : analysis->timings) stages.push_back(timing.stage);
  EXPECT_THAT(stages,
              ::testing::ElementsAre("pose", "pose_far_people", "pose_small_people", "clothing"));
  ASSERT_EQ(analysis->people.size(), 2u);
  for (const pipeline::PersonAnalysis& person : analysis->people) {
    EXPECT_FALSE(person.position.has_value());
    EXPECT_FALSE(person.posture.has_value());
    EXPECT_FALSE(person.arms.has_value());
    EXPECT_FALSE(person.face.has_value());
    EXPECT_FALSE(person.stature.has_value());
    EXPECT_FALSE(person.attention.has_value());
  }

  const auto people = FindPeople(**pipeline, image);
  ASSERT_TRUE(people.ok()) << people.status();
  ASSERT_EQ(people->size(), 2u);
  for (std::size_t i = 0; i < people->size(); ++i) {
    EXPECT_EQ((*people)[i].box.x, analysis->people[i].body.bbox.x);
    EXPECT_EQ((*people)[i].box.width, analysis->people[i].body.bbox.width);
    EXPECT_FALSE((*people)[i].clothing.shirt.empty()) << "person " << i;
  }
  // A person's box finds their own clothing.
  const auto same = ClothingInBox(*people, (*people)[0].box);
  ASSERT_FALSE(same.empty());
  EXPECT_LT(*target_id::ClothingDistance(same, (*people)[0].clothing), 1e-6);
}

TEST(FindPeopleTest, PastItsDeadlineIsDeadlineExceeded) {
  auto pipeline = pipeline::Pipeline::Create(pipeline::PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  const cv::Mat image = cv::imread((core::DataDir() / "opencv/basketball1.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";
  const auto late =
      FindPeople(**pipeline, image, std::chrono::steady_clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kDeadlineExceeded) << late.status();
}

}  // namespace
}  // namespace pmf::following
