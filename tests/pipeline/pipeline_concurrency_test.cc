// One pipeline and one face gallery shared by four threads, as the server's
// handler threads share them, without gRPC in between (so ThreadSanitizer,
// scripts/test --sanitize thread, sees every access; Debian's gRPC is not
// instrumented). Photo: face-api sample1.jpg, three women at a bar
// (tests/pose/labels/photos.txt).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/pipeline/stream_memory.h"

namespace pmf::pipeline {
namespace {

TEST(PipelineConcurrencyTest, FourThreadsShareOnePipelineGalleryAndStream) {
  cv::Mat photo =
      cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  cv::resize(photo, photo, {960, 600}, 0, 0, cv::INTER_AREA);
  const auto dir = std::filesystem::path(::testing::TempDir()) /
                   ("pmf-pipeline-concurrency-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  face_gallery::GalleryConfig gallery_config;
  gallery_config.path = dir / "faces.db";
  auto gallery = face_gallery::Gallery::Open(gallery_config);
  ASSERT_TRUE(gallery.ok()) << gallery.status();
  PipelineConfig config;
  config.pose.instances = 2;  // two network copies leased by four threads
  auto pipeline = Pipeline::Create(config, gallery->get());
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  ASSERT_TRUE((*pipeline)->FaceStatus().ok()) << (*pipeline)->FaceStatus();

  // One frame alone first: the women are learned, the reference count is set.
  AnalyzeOptions one_off;
  const auto first = (*pipeline)->Analyze(photo, one_off);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_GE(first->people.size(), 2u) << "three women at the bar";
  const std::size_t known = (*gallery)->size();
  ASSERT_GE(known, 1u);

  // Threads 0 and 1: one-off frames; 2 and 3: the same stream at once (a
  // robot's two clients may send frames of one stream_id concurrently).
  StreamMemory shared_stream;
  std::atomic<int> failures{0}, wrong_counts{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int call = 0; call < 3; ++call) {
        AnalyzeOptions options;
        options.now_ms = 1'700'000'000'000 + 100 * call;
        if (t >= 2) options.memory = &shared_stream;
        const auto analysis = (*pipeline)->Analyze(photo, options);
        if (!analysis.ok()) {
          ++failures;
        } else if (analysis->people.size() != first->people.size()) {
          ++wrong_counts;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(wrong_counts.load(), 0) << "every frame shows the same people";
  EXPECT_EQ((*gallery)->size(), known) << "the same women matched, nobody learned twice";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::pipeline
