// The 128-D face descriptor of dlib's ResNet (face_recognition's encoding),
// the L2 distance it is compared with, and its on-disk form.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "pmf/core/status.h"

namespace pmf::face_gallery {

inline constexpr std::size_t kEmbeddingSize = 128;
using Embedding = std::array<float, kEmbeddingSize>;  // dlib face descriptor

// Squared L2 distance. Eight independent partial sums: a single running sum
// is a serial dependency chain the compiler may not reorder (no -ffast-math),
// which made the gallery scan ~4x slower than SIMD-width accumulators.
inline float SquaredDistance(const float* a, const float* b) {
  constexpr std::size_t kLanes = 8;
  static_assert(kEmbeddingSize % kLanes == 0);
  float sums[kLanes] = {};
  for (std::size_t i = 0; i < kEmbeddingSize; i += kLanes) {
    for (std::size_t k = 0; k < kLanes; ++k) {
      const float d = a[i + k] - b[i + k];
      sums[k] += d * d;
    }
  }
  float total = 0.0f;
  for (float s : sums) total += s;
  return total;
}

// L2 (Euclidean) distance, face_recognition's face_distance.
float Distance(const Embedding& a, const Embedding& b);

// InvalidArgument naming the first NaN or infinite value.
core::Status CheckFinite(const Embedding& e);

// [bytes] 128 float32, little-endian, in index order.
inline constexpr std::size_t kEncodedEmbeddingSize = kEmbeddingSize * sizeof(float);
std::string EncodeEmbedding(const Embedding& e);
// DataLoss when the size is not kEncodedEmbeddingSize or a value is not finite.
core::StatusOr<Embedding> DecodeEmbedding(std::string_view bytes);

}  // namespace pmf::face_gallery
