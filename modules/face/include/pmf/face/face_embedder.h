// dlib's face recognition, as the face_recognition library runs it: 5-point
// landmarks on the face box, a 150x150 chip aligned on them
// (get_face_chip_details(shape, 150, 0.25)), and the ResNet metric network's
// 128-D embedding. Two faces are the same person when the L2 distance of
// their embeddings is <= 0.6 (dlib's threshold; reference.md 3.6).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::face {

using Embedding = std::array<float, 128>;

// dlib's same-person threshold: its ResNet was trained so that embeddings of
// one person lie within 0.6 (99.38% on LFW, dlib's dnn_face_recognition_ex.cpp).
inline constexpr float kSamePersonDistance = 0.6f;

// L2 distance; 0 = identical, dlib: <= 0.6 same person.
float Distance(const Embedding& a, const Embedding& b);

// The aligned chip's side: fixed by the network's input layer (input_rgb_image_sized<150>).
inline constexpr int kChipSize = 150;  // [px]

struct FaceObservation {
  core::Box box;                         // [px] the face box it was computed from
  std::array<cv::Point2f, 5> landmarks;  // [px] dlib's 5-point order: one eye's two
                                         // corners (0, 1), the other's (2, 3), nose base (4)
  cv::Mat chip;                          // kChipSize x kChipSize BGR, aligned on the landmarks
  Embedding embedding{};
};

// Who runs the ResNet. Both compute dlib's network with dlib's weights
// (tests/face compare them chip by chip):
//   kXnnpack: pmf's XNNPACK graph of it (pmf/nn); the default, 2-3x faster.
//   kDlib: dlib's own forward pass on OpenBLAS, the reference.
enum class EmbeddingBackend { kXnnpack, kDlib };
// As a config file spells them; the two functions below read this table.
inline constexpr std::array<std::pair<EmbeddingBackend, std::string_view>, 2>
    kEmbeddingBackendNames{
        {{EmbeddingBackend::kXnnpack, "xnnpack"}, {EmbeddingBackend::kDlib, "dlib"}}};
// "xnnpack" / "dlib"; INVALID_ARGUMENT otherwise.
core::StatusOr<EmbeddingBackend> ParseEmbeddingBackend(std::string_view name);
std::string_view EmbeddingBackendName(EmbeddingBackend backend);

struct FaceEmbedderConfig {
  EmbeddingBackend backend = EmbeddingBackend::kXnnpack;
  // Empty = core::ModelsDir()/dlib/shape_predictor_5_face_landmarks.dat.
  std::string landmarks_model_path;
  // Empty = core::ModelsDir()/dlib/dlib_face_recognition_resnet_model_v1.dat.
  std::string embedding_model_path;
  // Border around the landmark-aligned face in the chip, as a fraction of
  // the face: 0.25 is what dlib's example and face_recognition use, and what
  // the network was trained with.
  double chip_padding = 0.25;
  // Chips per forward pass in EmbedAll (dlib's default mini-batch is 16).
  int batch_size = 16;
  // Copies of the network that run at once (several faces of a frame, or
  // concurrent calls); 0 = one per hardware thread, at most kMaxWorkers.
  // dlib backend: with more than one, OpenBLAS is set to one thread per call: its thread
  // pool serialises concurrent callers (docs/faces.md has the timings).
  // Each copy holds ~25 MB of weights and activations.
  int workers = 0;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("embedding_backend", backend, kEmbeddingBackendNames);
    f("landmarks_model_path", landmarks_model_path);
    f("embedding_model_path", embedding_model_path);
    f("chip_padding", chip_padding);
    f("embedding_batch_size", batch_size);
    f("embedding_workers", workers);
  }
  core::Status Validate() const;
};

inline constexpr int kMaxWorkers = 8;

// What the face stage needs of an embedder: landmarks, chip and 128-D
// embedding of a face box. An interface so that tests of what is built on it
// (the face stage, the face RPCs) can run without dlib's model files.
class FaceEmbedder {
 public:
  // dlib's ResNet (ResNetFaceEmbedder) with `config`'s backend and files.
  static core::StatusOr<std::unique_ptr<FaceEmbedder>> Create(const FaceEmbedderConfig& config);
  virtual ~FaceEmbedder() = default;

  // Landmarks, chip and embedding of the face in `face` (a detector box).
  // INVALID_ARGUMENT for an empty or non-BGR image or a box that does not
  // overlap the image. Thread-safe.
  core::StatusOr<FaceObservation> Embed(const cv::Mat& bgr, const core::Box& face);
  // The same for several faces of one image.
  virtual core::StatusOr<std::vector<FaceObservation>> EmbedAll(
      const cv::Mat& bgr, std::span<const core::Box> faces) = 0;
  // Embeddings of chips that are already aligned kChipSize x kChipSize BGR
  // images (dlib's examples/johns are), without landmarks: as dlib's own
  // example feeds its chips.
  virtual core::StatusOr<std::vector<Embedding>> EmbedChips(std::span<const cv::Mat> chips) = 0;

  // Names the model and its version, for AnalyzeResponse.model_versions.
  virtual std::string ModelVersion() const = 0;
  virtual const FaceEmbedderConfig& config() const = 0;
};

// dlib's face recognition ResNet, on XNNPACK or dlib's own forward pass.
class ResNetFaceEmbedder final : public FaceEmbedder {
 public:
  static core::StatusOr<std::unique_ptr<ResNetFaceEmbedder>> Create(
      const FaceEmbedderConfig& config);
  ~ResNetFaceEmbedder() override;

  // Each forward pass takes one of the network copies (dlib nets keep their
  // activations in the net object); several faces are split across the
  // copies and batched through each.
  core::StatusOr<std::vector<FaceObservation>> EmbedAll(const cv::Mat& bgr,
                                                        std::span<const core::Box> faces) override;
  core::StatusOr<std::vector<Embedding>> EmbedChips(std::span<const cv::Mat> chips) override;

  // "dlib_face_recognition_resnet_model_v1 + shape_predictor_5_face_landmarks (Debian
  // dlib 19.24+dfsg-1)".
  std::string ModelVersion() const override;
  const FaceEmbedderConfig& config() const override { return config_; }

 private:
  struct Networks;  // dlib and XNNPACK types stay out of this header
  ResNetFaceEmbedder(FaceEmbedderConfig config, std::unique_ptr<Networks> networks);

  FaceEmbedderConfig config_;
  std::unique_ptr<Networks> networks_;
};

}  // namespace pmf::face
