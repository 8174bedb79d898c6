// The measurements behind QualityConfig's defaults: how far an embedding
// drifts from the same face's full-quality one as the face shrinks (face-api
// sample1.jpg, the three women scaled down) and as the chip blurs (dlib's
// johns chips, Gaussian blur). Printed; the defaults are then checked against
// the same data.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "face_photos.h"
#include "pmf/face/face_quality.h"
#include "pmf/face/keypoint_face_detector.h"

namespace pmf::face {
namespace {

std::vector<cv::Mat> JohnsChips() {
  std::vector<std::filesystem::path> files;
  const auto root = core::DataDir() / "dlib" / "johns";
  if (std::filesystem::is_directory(root)) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
      if (entry.path().extension() == ".jpg") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> chips;
  for (const auto& file : files) chips.push_back(cv::imread(file.string()));
  EXPECT_EQ(chips.size(), 55u) << "missing " << root << "; run scripts/setup";
  return chips;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

TEST(FaceQualityMeasureTest, BlurMovesTheEmbeddingAndTheGateCatchesIt) {
  FaceEmbedder* embedder = testing::SharedEmbedder();
  ASSERT_NE(embedder, nullptr);
  const std::vector<cv::Mat> chips = JohnsChips();
  ASSERT_FALSE(chips.empty());
  auto originals = embedder->EmbedChips(chips);
  ASSERT_TRUE(originals.ok()) << originals.status();
  const QualityConfig gate;
  for (const double sigma : {0.0, 1.0, 1.5, 2.0, 3.0, 4.0}) {
    std::vector<cv::Mat> blurred;
    std::vector<double> sharpness;
    for (const cv::Mat& chip : chips) {
      cv::Mat out = chip.clone();
      if (sigma > 0) cv::GaussianBlur(chip, out, cv::Size(), sigma);
      sharpness.push_back(ChipSharpness(out));
      blurred.push_back(out);
    }
    auto embeddings = embedder->EmbedChips(blurred);
    ASSERT_TRUE(embeddings.ok()) << embeddings.status();
    std::vector<double> drift;
    int rejected = 0;
    for (std::size_t i = 0; i < chips.size(); ++i) {
      drift.push_back(Distance((*originals)[i], (*embeddings)[i]));
      if (sharpness[i] < gate.min_sharpness) ++rejected;
    }
    std::cout << std::fixed << std::setprecision(3) << "johns blur sigma " << sigma
              << " px: sharpness min " << *std::min_element(sharpness.begin(), sharpness.end())
              << " median " << Median(sharpness) << " max "
              << *std::max_element(sharpness.begin(), sharpness.end()) << "; drift median "
              << Median(drift) << " max " << *std::max_element(drift.begin(), drift.end())
              << "; gate rejects " << rejected << "/" << chips.size() << "\n";
    if (sigma == 0.0) {
      EXPECT_EQ(rejected, 0) << "the gate must pass dlib's own sharp chips";
    }
    if (sigma >= 3.0) {
      EXPECT_EQ(rejected, static_cast<int>(chips.size()));
    }
  }
}

TEST(FaceQualityMeasureTest, SmallFacesDriftAndTheGateCatchesThem) {
  FaceEmbedder* embedder = testing::SharedEmbedder();
  pose::MoveNetDetector* pose = testing::SharedPoseDetector();
  ASSERT_NE(embedder, nullptr);
  ASSERT_NE(pose, nullptr);
  const cv::Mat image = testing::ReadPhoto("face-api/sample1.jpg");
  ASSERT_FALSE(image.empty());
  auto people = pose->Detect(image);
  ASSERT_TRUE(people.ok()) << people.status();
  std::vector<core::Box> boxes;
  for (const core::Person& person : *people) {
    if (auto face = FaceBoxFromHead(person, 0.1f)) boxes.push_back(face->box);
  }
  ASSERT_EQ(boxes.size(), 3u);
  auto originals = embedder->EmbedAll(image, boxes);
  ASSERT_TRUE(originals.ok()) << originals.status();
  const QualityConfig gate;
  for (const double scale : {1.0, 0.5, 0.35, 0.25, 0.18, 0.12, 0.08}) {
    cv::Mat small;
    cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
    std::vector<core::Box> scaled;
    for (const core::Box& box : boxes) {
      scaled.push_back({box.x * static_cast<float>(scale), box.y * static_cast<float>(scale),
                        box.width * static_cast<float>(scale),
                        box.height * static_cast<float>(scale)});
    }
    auto faces = embedder->EmbedAll(small, scaled);
    ASSERT_TRUE(faces.ok()) << faces.status();
    std::cout << std::fixed << std::setprecision(3) << "sample1 x" << scale << ":";
    for (std::size_t i = 0; i < faces->size(); ++i) {
      const Quality quality = AssessQuality((*faces)[i], 1.0f, gate);
      const float drift = Distance((*originals)[i].embedding, (*faces)[i].embedding);
      std::cout << "  eyes " << std::setprecision(1) << quality.face_px << " px sharpness "
                << quality.sharpness << " drift " << std::setprecision(3) << drift
                << (quality.usable ? "" : " (rejected)");
      // What the gate lets through stays close to the person (measured <= 0.16).
      if (quality.usable) {
        EXPECT_LT(drift, 0.2f) << "an accepted face drifts too far";
      }
      // The full-size faces (eyes 73-80 px) must pass.
      if (scale == 1.0) {
        EXPECT_TRUE(quality.usable) << quality.reason;
      }
    }
    std::cout << "\n";
  }
}

}  // namespace
}  // namespace pmf::face
