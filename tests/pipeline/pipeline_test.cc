// The frame pipeline with the real pose model on a real photo.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <cmath>

#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/pipeline/stream_memory.h"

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
  std::vector<std::string> stages;
  for (const StageTiming& timing : analysis->timings) {
    stages.push_back(timing.stage);
    EXPECT_GE(timing.milliseconds, 0.0) << timing.stage;
  }
  EXPECT_THAT(stages,
              ::testing::ElementsAre("pose", "pose_far_people", "pose_small_people", "position",
                                     "posture", "gestures", "clothing", "social"));
  EXPECT_GT(analysis->timings[0].milliseconds, 0.0);
  // Both men are large in the frame: each has a position, a posture, arms and a shirt.
  for (const PersonAnalysis& person : analysis->people) {
    EXPECT_TRUE(person.position.has_value());
    EXPECT_TRUE(person.posture.has_value());
    EXPECT_TRUE(person.arms.has_value());
    EXPECT_TRUE(person.shirt.has_value());
  }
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

cv::Mat Basketball() { return cv::imread((core::DataDir() / "opencv/basketball1.png").string()); }

TEST(PipelineTest, FeaturesTurnStagesOff) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  AnalyzeOptions options;
  options.features = {.position = false, .posture = true, .gestures = false, .clothing = false};
  const auto analysis = pipeline->Analyze(Basketball(), options);
  ASSERT_TRUE(analysis.ok()) << analysis.status();
  ASSERT_FALSE(analysis->people.empty());
  for (const PersonAnalysis& person : analysis->people) {
    EXPECT_FALSE(person.position.has_value());
    EXPECT_TRUE(person.posture.has_value());
    EXPECT_FALSE(person.arms.has_value());
    EXPECT_FALSE(person.shirt.has_value());
    EXPECT_FALSE(person.trousers.has_value());
  }
}

TEST(PipelineTest, CameraOptionsAreCheckedBeforeTheNetworkRuns) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  AnalyzeOptions unknown;
  unknown.calibration_profile = "no-such-robot";
  EXPECT_EQ(pipeline->Analyze(Basketball(), unknown).status().code(), absl::StatusCode::kNotFound);
  AnalyzeOptions fisheye;
  fisheye.horizontal_fov_deg = 200.0;
  EXPECT_EQ(pipeline->Analyze(Basketball(), fisheye).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PipelineTest, ANamedProfileSetsTheDistanceScale) {
  // A profile whose limbs are all twice as long in pixels as the average
  // adult's (a person twice as tall) puts the same people twice as far away.
  // The limb distance alone: the ground contact does not depend on a profile.
  PipelineConfig config;
  config.position.ground_contact = false;
  geometry::CameraModel camera;
  camera.image_width = 640;
  camera.image_height = 480;
  geometry::CalibrationProfile giant = geometry::DefaultProfile(camera);
  for (const geometry::Limb limb : geometry::AllLimbs()) {
    for (std::size_t i = 0; i < giant.distances_m().size(); ++i) {
      if (const auto length = giant.length_px(limb, i)) {
        ASSERT_TRUE(giant.SetLength(limb, i, 2 * *length).ok());
      }
    }
  }
  config.profiles.emplace("giant", giant);
  auto pipeline = Pipeline::Create(config);
  ASSERT_TRUE(pipeline.ok()) << pipeline.status();
  AnalyzeOptions options;
  options.calibration_profile = "giant";
  const auto named = (*pipeline)->Analyze(Basketball(), options);
  const auto by_default = (*pipeline)->Analyze(Basketball());
  ASSERT_TRUE(named.ok() && by_default.ok());
  ASSERT_EQ(named->people.size(), by_default->people.size());
  for (std::size_t i = 0; i < named->people.size(); ++i) {
    ASSERT_TRUE(named->people[i].position && by_default->people[i].position);
    // [m] 2% slack: the reference limb is chosen the same way in both.
    EXPECT_NEAR(named->people[i].position->x, 2 * by_default->people[i].position->x,
                0.02 * 2 * by_default->people[i].position->x);
  }
}

// opencv's vtest.avi, frame 0: a woman walking on the right at about (665, 285),
// 80 px tall in the 768x576 frame (tests/pipeline/labels/people.txt).
TEST(PipelineTest, ASecondLookAtASmallWalkerSeesHerStanding) {
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  cv::Mat frame;
  ASSERT_TRUE(video.read(frame)) << "run scripts/setup";
  auto posture_of_walker = [&](int max_people) {
    PipelineConfig config;
    config.small_people.max_people = max_people;
    auto pipeline = Pipeline::Create(config);
    EXPECT_TRUE(pipeline.ok()) << pipeline.status();
    const auto analysis = (*pipeline)->Analyze(frame);
    EXPECT_TRUE(analysis.ok()) << analysis.status();
    for (const PersonAnalysis& person : analysis->people) {
      const core::Keypoint& nose = person.body.at(core::KeypointId::kNose);
      if (std::hypot(nose.x - 657, nose.y - 254) < 30) return person.posture->posture;
    }
    ADD_FAILURE() << "the walker at (657, 254) was not found";
    return geometry::Posture::kUndefined;
  };
  EXPECT_NE(posture_of_walker(/*max_people=*/0), geometry::Posture::kStanding);
  EXPECT_EQ(posture_of_walker(/*max_people=*/3), geometry::Posture::kStanding);
}

// vtest.avi frames 150-152 as a stream: the far-people tiles run on every other frame
// (reuse.far_people_every_frames 2); on the frame between, the walkers they
// found beyond the whole frame are still there, flagged as carried unless
// that frame's second look found them again, and the frame after runs the
// tiles again. The far walkers are the ones the whole frame misses (60 % of
// such people found by whole frames alone on vtest, pose/far_people.h).
TEST(PipelineTest, AStreamKeepsItsFarWalkersBetweenTilePasses) {
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  // From frame 150 on (a labelled frame, tests/pipeline/labels/people.txt):
  // the tiles find walkers there the whole frame misses.
  for (int i = 0; frames.size() < 3 && video.read(frame); ++i) {
    if (i >= 150) frames.push_back(frame.clone());
  }
  ASSERT_EQ(frames.size(), 3u) << "run scripts/setup";
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  auto far_ms = [](const FrameAnalysis& analysis) {
    for (const StageTiming& timing : analysis.timings) {
      if (timing.stage == "pose_far_people") return timing.milliseconds;
    }
    return -1.0;
  };
  StreamMemory memory;
  std::vector<FrameAnalysis> fast, full;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    AnalyzeOptions options;
    options.now_ms = 1000 + static_cast<std::int64_t>(i) * 40;  // vtest: 25 fps
    auto alone = pipeline->Analyze(frames[i], options);         // no memory: tiles every frame
    ASSERT_TRUE(alone.ok()) << alone.status();
    full.push_back(std::move(*alone));
    options.memory = &memory;
    auto streamed = pipeline->Analyze(frames[i], options);
    ASSERT_TRUE(streamed.ok()) << streamed.status();
    fast.push_back(std::move(*streamed));
  }
  int carried = 0;
  for (const PersonAnalysis& person : fast[1].people) {
    if (!person.far_people_age_ms) continue;
    EXPECT_DOUBLE_EQ(*person.far_people_age_ms, 40.0);
    ++carried;
  }
  std::printf(
      "vtest frames 150-152, people fast / tiles every frame: %zu/%zu, %zu/%zu, %zu/%zu; "
      "far people carried on frame 1: %d; tiles [ms] %.2f, %.2f, %.2f\n",
      fast[0].people.size(), full[0].people.size(), fast[1].people.size(), full[1].people.size(),
      fast[2].people.size(), full[2].people.size(), carried, far_ms(fast[0]), far_ms(fast[1]),
      far_ms(fast[2]));
  EXPECT_EQ(fast[0].people.size(), full[0].people.size());
  EXPECT_GT(fast[0].people.size(), 0u);
  EXPECT_GE(carried, 1) << "frame 1 carries the walkers frame 0's tiles found";
  // Frame 1 carries the far walkers instead of looking for them: no pass;
  // one the tiles would have found there first comes a frame late.
  EXPECT_LT(far_ms(fast[1]), 0.5 * far_ms(full[1]));
  EXPECT_LE(
      std::abs(static_cast<int>(fast[1].people.size()) - static_cast<int>(full[1].people.size())),
      1);
  EXPECT_EQ(fast[2].people.size(), full[2].people.size()) << "frame 2 runs the tiles again";
  EXPECT_GT(far_ms(fast[2]), 0.5 * far_ms(full[2]));
}

// Walkers of vtest.avi (every one of them stands, tests/pipeline/labels/
// people.txt), looked at again with a pass per crop and with three crops side
// by side in one pass: the packed look must see them standing as often.
TEST(PipelineTest, PackedSecondLookSeesWalkersStandingAsOftenAsOnePassEach) {
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  for (int i = 0; video.read(frame); ++i) {
    if (i % 40 == 0) frames.push_back(frame.clone());
  }
  ASSERT_GE(frames.size(), 15u) << "run scripts/setup";
  auto standing_of = [&](int crops_per_pass) {
    PipelineConfig config;
    config.small_people.crops_per_pass = crops_per_pass;
    auto pipeline = Pipeline::Create(config);
    EXPECT_TRUE(pipeline.ok()) << pipeline.status();
    std::pair<int, int> standing_of_all{0, 0};
    for (const cv::Mat& f : frames) {
      const auto analysis = (*pipeline)->Analyze(f);
      EXPECT_TRUE(analysis.ok()) << analysis.status();
      for (const PersonAnalysis& person : analysis->people) {
        standing_of_all.first += person.posture->posture == geometry::Posture::kStanding;
        ++standing_of_all.second;
      }
    }
    return standing_of_all;
  };
  const auto [separate, separate_people] = standing_of(1);
  const auto [packed, packed_people] = standing_of(3);
  std::printf("walkers said standing over %zu vtest frames: a pass each %d/%d, packed %d/%d\n",
              frames.size(), separate, separate_people, packed, packed_people);
  EXPECT_EQ(packed_people, separate_people);  // the second look never adds or drops people
  EXPECT_GE(packed, separate - 1);
  EXPECT_GE(packed, 0.8 * packed_people);
}

// Real keypoints at known distance ratios: the left man of basketball1.png
// (standing, whole body in view) shrunk by 1/k into a grey frame of the same
// size is the same man k times as far from the same camera. His true distance
// is unknown, so the test checks that the estimate scales with k.
TEST(PipelineTest, DistanceGrowsWithTheShrinkOfARealPerson) {
  auto pipeline = MakePipeline();
  ASSERT_NE(pipeline, nullptr);
  const cv::Mat photo = Basketball();
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  // Keep only the left half (the man with the ball), centred, so the other
  // man does not shrink into the crop's neighbourhood.
  auto distance_at = [&](double k) -> double {
    cv::Mat frame(photo.size(), photo.type(), cv::Scalar::all(110));
    cv::Mat small;
    cv::resize(photo(cv::Rect(0, 0, 300, photo.rows)), small, {}, 1.0 / k, 1.0 / k, cv::INTER_AREA);
    small.copyTo(frame(cv::Rect((frame.cols - small.cols) / 2, (frame.rows - small.rows) / 2,
                                small.cols, small.rows)));
    const auto analysis = pipeline->Analyze(frame);
    EXPECT_TRUE(analysis.ok()) << analysis.status();
    if (!analysis.ok() || analysis->people.empty()) return 0.0;
    // The largest person is the man.
    const PersonAnalysis* man = &analysis->people.front();
    for (const PersonAnalysis& p : analysis->people) {
      if (p.body.bbox.height > man->body.bbox.height) man = &p;
    }
    if (!man->position) return 0.0;
    std::printf("  k = %.1f: %.2f m by %s\n", k, man->position->distance,
                std::string(geometry::LimbName(man->position->reference_limb)).c_str());
    return man->position->distance;
  };
  const double base = distance_at(1.0);
  ASSERT_GT(base, 0.5);
  std::printf("distance of basketball1's left man shrunk by 1/k: base (k = 1) %.2f m\n", base);
  for (double k : {1.5, 2.0, 3.0, 4.0}) {
    const double d = distance_at(k);
    std::printf("          ratio %.2f (error %+.1f %%)\n", d / base, 100 * (d / base - k) / k);
    // Measured by the limbs alone: -0.5 % at k = 1.5, +7.5 % at 2, -0.6 % at
    // 3, -1.3 % at 4 (with the arms competing, as in the original, a forearm
    // won: -9 % and -19 % at 1.5 and 2; PositionConfig::arms_with_body_limbs).
    // Fused with the ground contact (the default): -2.0, +3.2, -7.0, -8.8 %:
    // the floor is taken through Pepper's level 1.15 m camera, which
    // basketball1's camera is not (pmf calibrate's floor fit on these frames:
    // 1.08 m, 1.0 deg down; docs/calibration.md).
    EXPECT_NEAR(d / base, k, 0.12 * k) << "k = " << k;
  }
}

}  // namespace
}  // namespace pmf::pipeline
