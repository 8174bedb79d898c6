// The pose network's int8 precision against float32 on the labelled people
// photos (labels/people.txt), through the whole pipeline: the same labelled
// people found, the same posture for each, and keypoints within a stated
// tolerance of float32's, printed per keypoint type (docs/pose-precision.md
// holds the table). The halves are the ones tools/labels/pose_calibration.txt
// states: the value ranges were measured on half A only.
//
// Tolerance, stated before int8 was first run on these photos: per keypoint
// type, the median distance between the int8 and float32 keypoint is at most
// 2 px of the original photo; every labelled person float32 finds, int8
// finds, with the same posture.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nearest_nose.h"
#include "people_labels.h"
#include "pmf/geometry/limbs.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

using testing::ImageLabel;

// docs/pose-precision.md, stated before the first int8 run.
constexpr double kMedianTolerancePx = 2.0;
// A labelled nose further than this share of the image's longer side from
// every detected nose is a person not found (people_photos_test.cc's rule).
constexpr double kMatchTolerance = 0.1;

// Half A (the calibration photos, tools/labels/pose_calibration.txt).
bool InHalfA(const ImageLabel& label) {
  static const std::set<std::string> stills = {"face-api/sample1.jpg", "face-api/sample3.jpg",
                                               "face-api/sample5.jpg", "opencv/messi5.jpg"};
  if (label.frame >= 0) return label.frame == 0 || label.frame == 300 || label.frame == 600;
  return stills.count(label.file) > 0;
}

struct Comparison {
  std::array<std::vector<double>, core::kNumCocoKeypoints> errors_px;
  int labelled = 0, found_fp32 = 0, found_int8_too = 0, same_posture = 0;
  int people_fp32 = 0, people_int8 = 0;  // all detections
  std::vector<std::string> differences;
};

FrameAnalysis Analyze(Pipeline& pipeline, const cv::Mat& image) {
  AnalyzeOptions options;
  options.features = Features::PoseOnly();
  options.features.posture = true;
  auto analysis = pipeline.Analyze(image, options);
  EXPECT_TRUE(analysis.ok()) << analysis.status();
  return analysis.ok() ? *analysis : FrameAnalysis{};
}

void CompareKeypoints(const core::Person& fp32, const core::Person& int8, Comparison& out) {
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    const core::Keypoint& a = fp32.keypoints[k];
    if (a.score < geometry::kDefaultMinKeypointScore) continue;  // pmf does not use it
    const core::Keypoint& b = int8.keypoints[k];
    out.errors_px[k].push_back(std::hypot(a.x - b.x, a.y - b.y));
  }
}

std::string Posture(const PersonAnalysis& person) {
  return person.posture ? std::string(geometry::PostureName(person.posture->posture)) : "none";
}

void CompareImage(const ImageLabel& label, Pipeline& fp32, Pipeline& int8, Comparison& out) {
  auto image = testing::LoadLabelledImage(label);
  ASSERT_TRUE(image.ok()) << image.status();
  const FrameAnalysis a = Analyze(fp32, *image);
  const FrameAnalysis b = Analyze(int8, *image);
  out.people_fp32 += static_cast<int>(a.people.size());
  out.people_int8 += static_cast<int>(b.people.size());
  const cv::Size unrotated =
      label.rotate_degrees ? cv::Size(image->rows, image->cols) : image->size();
  const double tolerance = kMatchTolerance * std::max(image->cols, image->rows);
  for (const testing::PersonLabel& person : label.people) {
    ++out.labelled;
    const cv::Point2f nose = testing::RotatePoint(label, person.nose, unrotated);
    const int i = testing::NearestNose(a, nose, tolerance);
    if (i < 0) continue;
    ++out.found_fp32;
    const int j = testing::NearestNose(b, nose, tolerance);
    std::string where = label.file;
    if (label.frame >= 0) {
      where += '@';
      where += std::to_string(label.frame);
    }
    if (label.rotate_degrees != 0) where += " turned";
    where += " " + person.where;
    if (j < 0) {
      out.differences.push_back(where + ": int8 does not find this person");
      continue;
    }
    ++out.found_int8_too;
    CompareKeypoints(a.people[i].body, b.people[j].body, out);
    if (Posture(a.people[i]) == Posture(b.people[j])) {
      ++out.same_posture;
    } else {
      out.differences.push_back(where + ": posture " + Posture(a.people[i]) + " (fp32) vs " +
                                Posture(b.people[j]) + " (int8)");
    }
  }
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
}

void Print(const char* half, const Comparison& c) {
  std::printf(
      "\n%s: %d labelled people, fp32 finds %d, int8 finds %d of them, same posture %d; "
      "all detections fp32 %d, int8 %d\n",
      half, c.labelled, c.found_fp32, c.found_int8_too, c.same_posture, c.people_fp32,
      c.people_int8);
  std::printf("| keypoint | n | median [px] | 90 %% [px] | max [px] |\n|---|---|---|---|---|\n");
  std::vector<double> all;
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    const auto& e = c.errors_px[k];
    all.insert(all.end(), e.begin(), e.end());
    std::printf("| %s | %zu | %.2f | %.2f | %.2f |\n",
                std::string(core::KeypointName(static_cast<core::KeypointId>(k))).c_str(), e.size(),
                Quantile(e, 0.5), Quantile(e, 0.9), Quantile(e, 1.0));
  }
  std::printf("| all | %zu | %.2f | %.2f | %.2f |\n", all.size(), Quantile(all, 0.5),
              Quantile(all, 0.9), Quantile(all, 1.0));
  for (const std::string& d : c.differences) std::printf("  %s\n", d.c_str());
}

void CheckHalf(bool half_a) {
  auto labels = testing::LoadPeopleLabels(PMF_PEOPLE_LABELS);
  ASSERT_TRUE(labels.ok()) << labels.status();
  PipelineConfig fp32_config, int8_config;
  // Every pass in one precision: the whole frame, the far-people tiles, the second look.
  fp32_config.pose.precision = pose::MoveNetConfig::Precision::kFp32;
  fp32_config.pose.small_people_precision = pose::MoveNetConfig::Precision::kFp32;
  int8_config.pose.precision = pose::MoveNetConfig::Precision::kInt8;
  int8_config.pose.small_people_precision = pose::MoveNetConfig::Precision::kInt8;
  auto fp32 = Pipeline::Create(fp32_config);
  ASSERT_TRUE(fp32.ok()) << fp32.status() << " (run scripts/setup)";
  auto int8 = Pipeline::Create(int8_config);
  ASSERT_TRUE(int8.ok()) << int8.status() << " (run scripts/setup)";
  Comparison c;
  for (const ImageLabel& label : *labels) {
    if (InHalfA(label) == half_a) CompareImage(label, **fp32, **int8, c);
  }
  Print(half_a ? "half A (calibration)" : "half B (held out)", c);
  EXPECT_GT(c.found_fp32, 0);
  EXPECT_EQ(c.found_int8_too, c.found_fp32);
  EXPECT_EQ(c.same_posture, c.found_int8_too);
  for (std::size_t k = 0; k < core::kNumCocoKeypoints; ++k) {
    EXPECT_LE(Quantile(c.errors_px[k], 0.5), kMedianTolerancePx)
        << core::KeypointName(static_cast<core::KeypointId>(k));
  }
}

TEST(PosePrecisionPhotosTest, Int8KeepsFloat32PeopleAndPosturesOnTheCalibrationHalf) {
  CheckHalf(/*half_a=*/true);
}

TEST(PosePrecisionPhotosTest, Int8KeepsFloat32PeopleAndPosturesOnTheHeldOutHalf) {
  CheckHalf(/*half_a=*/false);
}

}  // namespace
}  // namespace pmf::pipeline
