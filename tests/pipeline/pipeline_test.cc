// The frame pipeline with the real pose model on a real photo.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

std::unique_ptr<Pipeline> MakePipeline() {
  auto pipeline = Pipeline::Create(PipelineConfig{});
  EXPECT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  return pipeline.ok() ? std::move(*pipeline) : nullptr;
}

TEST(PipelineTest, AnalyzeReportsPeopleSizeTimingsAndModels) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  // basketball1.png: two men in a corridor (tests/pose/labels/photos.txt).
  const cv::Mat image = cv::imread((core::DataDir() / "opencv/basketball1.png").string());
  ASSERT_FALSE(image.empty()) << "run scripts/setup";

  const auto analysis = pipeline->Analyze(image);

  ASSERT_TRUE(analysis.ok()) << analysis.status();
  EXPECT_EQ(analysis->people.size(), 2u);
  EXPECT_EQ(analysis->image_width, 640);
  EXPECT_EQ(analysis->image_height, 480);
  ASSERT_EQ(analysis->timings.size(), 5u);  // pose, position, posture, gestures, clothing
  EXPECT_EQ(analysis->timings[0].stage, "pose");
  EXPECT_GT(analysis->timings[0].milliseconds, 0.0);
  ASSERT_EQ(analysis->model_versions.size(), 1u);
  EXPECT_EQ(analysis->model_versions[0].first, "pose");
  EXPECT_NE(analysis->model_versions[0].second.find("movenet-multipose-lightning"),
            std::string::npos);
}

TEST(PipelineTest, RejectsImagesThatAreNotBgr) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  EXPECT_EQ(pipeline->Analyze(cv::Mat()).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(pipeline->Analyze(cv::Mat(10, 10, CV_8UC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(pipeline->Analyze(cv::Mat(10, 10, CV_32FC3)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PipelineTest, TinyImageIsServedNotCrashed) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  const auto analysis = pipeline->Analyze(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(90)));
  ASSERT_TRUE(analysis.ok()) << analysis.status();
  EXPECT_TRUE(analysis->people.empty());
}

}  // namespace
}  // namespace pmf::pipeline
