// Synthetic face descriptors shaped like dlib's, for tests and pmf-bench
// rows that need more faces than there are photos (a fleet's 100,000
// identities), from fixed seeds.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "pmf/face_gallery/embedding.h"

namespace pmf::face_gallery::testing {

// Descriptors shaped like dlib's: norm ~1.45 (dlib's johns chips and their
// variations: 1.36-1.55, tests/face_gallery_matrix/embedding_matrix_dlib_test),
// different people ~0.9 apart (johns: median 0.905, docs/faces.md), views of
// one person ~0.3 apart (median 0.32). A person's centre shares a direction
// common to all faces, cos 0.8 between two centres: 1.45 sqrt(2 - 2 * 0.8) =
// 0.92; a view is the centre moved 0.156 (of the unit vector) in a random
// direction: 1.45 sqrt(2) 0.156 = 0.32 between two views.
class DlibShaped {
 public:
  explicit DlibShaped(std::uint32_t seed = 22) : common_(Direction(seed)) {}

  // The point a person's views scatter around.
  Embedding Centre(std::uint32_t person) const {
    return Mix(common_, kCommonShare, Direction(Seed(person, 0xffffffffu)));
  }
  // View `view` of the person whose Centre is `centre`.
  static Embedding View(const Embedding& centre, std::uint32_t person, std::uint32_t view) {
    const Embedding move = Direction(Seed(person, view));
    Embedding e;
    for (std::size_t k = 0; k < kEmbeddingSize; ++k) e[k] = centre[k] + kViewSpread * move[k];
    e = Normalized(e);
    for (float& v : e) v *= kNorm;
    return e;
  }
  Embedding View(std::uint32_t person, std::uint32_t view) const {
    return View(Centre(person), person, view);
  }

 private:
  static constexpr float kCommonShare = 0.8f;
  static constexpr float kViewSpread = 0.156f;
  static constexpr float kNorm = 1.45f;

  static std::uint32_t Seed(std::uint32_t person, std::uint32_t view) {
    return person * 2654435761u ^ (view + 0x9e3779b9u) * 40503u;
  }
  static Embedding Normalized(Embedding e) {
    double norm2 = 0.0;
    for (float v : e) norm2 += double{v} * v;
    const auto scale = static_cast<float>(1.0 / std::sqrt(norm2));
    for (float& v : e) v *= scale;
    return e;
  }
  static Embedding Direction(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    Embedding e;
    for (float& v : e) v = normal(rng);
    return Normalized(e);
  }
  // Unit vector with dot `share` to `common` (a random direction is nearly
  // orthogonal to it in 128-D).
  static Embedding Mix(const Embedding& common, float share, const Embedding& own) {
    Embedding e;
    const float a = std::sqrt(share), b = std::sqrt(1.0f - share);
    for (std::size_t k = 0; k < kEmbeddingSize; ++k) e[k] = a * common[k] + b * own[k];
    return Normalized(e);
  }

  Embedding common_;
};

}  // namespace pmf::face_gallery::testing
