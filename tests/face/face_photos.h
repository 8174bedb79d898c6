// Shared by the model tests: the real models, made once per test binary, and
// the face-api photos with the nose positions a person labelled.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/face/face_embedder.h"
#include "pmf/pose/movenet.h"

namespace pmf::face::testing {

// face-api/sample1.jpg (npm @vladmandic/face-api@1.7.15, demo/sample1.jpg):
// three women, faces towards the camera. Noses as labelled in
// tests/pose/labels/photos.txt, photo's left to right.
inline const std::vector<cv::Point2f>& Sample1Noses() {
  static const std::vector<cv::Point2f> noses = {{460, 501}, {915, 566}, {1541, 331}};
  return noses;
}

inline cv::Mat ReadPhoto(const std::string& file) {
  const std::string path = (core::DataDir() / file).string();
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty()) << "missing test photo " << path << "; run scripts/setup";
  return image;
}

inline FaceEmbedder* SharedEmbedder() {
  static FaceEmbedder* embedder = [] {
    auto created = FaceEmbedder::Create({});
    EXPECT_TRUE(created.ok()) << created.status();  // names scripts/setup when a model is missing
    return created.ok() ? created->release() : nullptr;
  }();
  return embedder;
}

inline pose::MoveNetDetector* SharedPoseDetector() {
  static pose::MoveNetDetector* detector = [] {
    auto created = pose::MoveNetDetector::Create({});
    EXPECT_TRUE(created.ok()) << created.status();
    return created.ok() ? created->release() : nullptr;
  }();
  return detector;
}

inline bool Contains(const core::Box& box, cv::Point2f point) {
  return point.x >= box.x && point.x <= box.x + box.width && point.y >= box.y &&
         point.y <= box.y + box.height;
}

}  // namespace pmf::face::testing
