// A face embedder without dlib's weights, for tests of what is built on the
// embedder (the face stage, the face RPCs): the chip is the face box's crop
// resized, the landmarks sit where an upright face has them, and the
// embedding is the crop's 8x16 grey thumbnail, mean removed, unit length.
// The same crop always gives the same embedding (distance 0); two different
// faces' thumbnails are far apart (unit vectors: distance sqrt(2 - 2 cos)).
// It says nothing about face recognition quality.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "pmf/face/face_embedder.h"

namespace pmf::face::testing {

class FakeFaceEmbedder final : public FaceEmbedder {
 public:
  explicit FakeFaceEmbedder(FaceEmbedderConfig config = {}) : config_(std::move(config)) {}

  // Fits ServerOptions::make_face_embedder.
  static core::StatusOr<std::unique_ptr<FaceEmbedder>> Make(const FaceEmbedderConfig& config) {
    return std::unique_ptr<FaceEmbedder>(new FakeFaceEmbedder(config));
  }

  core::StatusOr<std::vector<FaceObservation>> EmbedAll(const cv::Mat& bgr,
                                                        std::span<const core::Box> faces) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) {
      return absl::InvalidArgumentError("face embedding needs a non-empty 8-bit BGR image");
    }
    std::vector<FaceObservation> observations;
    for (const core::Box& face : faces) {
      const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(std::floor(face.x)),
                                              static_cast<int>(std::floor(face.y))),
                                    cv::Size(static_cast<int>(std::ceil(face.width)),
                                             static_cast<int>(std::ceil(face.height)))) &
                           cv::Rect(0, 0, bgr.cols, bgr.rows);
      if (box.empty()) return absl::InvalidArgumentError("the face box is outside the image");
      FaceObservation observation;
      observation.box = face;
      cv::resize(bgr(box), observation.chip, cv::Size(kChipSize, kChipSize), 0, 0, cv::INTER_AREA);
      // dlib's 5-point order: two corners of each eye, then the nose base.
      const float fractions[5][2] = {
          {0.70f, 0.38f}, {0.58f, 0.38f}, {0.30f, 0.38f}, {0.42f, 0.38f}, {0.50f, 0.62f}};
      for (int k = 0; k < 5; ++k) {
        observation.landmarks[static_cast<std::size_t>(k)] = {
            face.x + fractions[k][0] * face.width, face.y + fractions[k][1] * face.height};
      }
      observation.embedding = Thumbnail(observation.chip);
      observations.push_back(std::move(observation));
    }
    return observations;
  }

  core::StatusOr<std::vector<Embedding>> EmbedChips(std::span<const cv::Mat> chips) override {
    std::vector<Embedding> embeddings;
    for (const cv::Mat& chip : chips) embeddings.push_back(Thumbnail(chip));
    return embeddings;
  }

  std::string ModelVersion() const override { return "fake face embedder (tests only)"; }
  const FaceEmbedderConfig& config() const override { return config_; }

 private:
  static Embedding Thumbnail(const cv::Mat& chip) {
    cv::Mat grey, small;
    cv::cvtColor(chip, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, small, cv::Size(8, 16), 0, 0, cv::INTER_AREA);
    Embedding embedding{};
    double mean = cv::mean(small)[0], norm = 0.0;
    for (int i = 0; i < 128; ++i) {
      embedding[static_cast<std::size_t>(i)] =
          static_cast<float>(small.at<std::uint8_t>(i / 8, i % 8) - mean);
      norm +=
          double(embedding[static_cast<std::size_t>(i)]) * embedding[static_cast<std::size_t>(i)];
    }
    const float scale = norm > 0 ? static_cast<float>(1.0 / std::sqrt(norm)) : 0.0f;
    for (float& value : embedding) value *= scale;
    return embedding;
  }

  FaceEmbedderConfig config_;
};

}  // namespace pmf::face::testing
