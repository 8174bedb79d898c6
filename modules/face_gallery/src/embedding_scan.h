// The first pass of EmbeddingMatrix's searches (internal to the module): the
// 8-bit copy of the matrix against up to four quantized faces at once, each
// row's squared distance as an interval [lower, upper] that holds the float
// scan's value, and the rows whose lower end is small enough to be the
// answer. Three implementations of one contract: portable C++, AVX2 and
// AVX-512 VNNI, each compiled with a function-level target attribute so the
// build stays baseline x86-64 and EmbeddingMatrix picks one at run time.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "pmf/face_gallery/embedding.h"

namespace pmf::face_gallery::scan {

// Layout of the codes: blocks of kBlockRows rows; in a block, the values of
// dimensions 4g..4g+3 of its 16 rows lie together (64 bytes: row 0's four,
// row 1's four, ...), so one 64-byte load and one VNNI instruction give 16
// rows a 4-term dot product each, with no horizontal sums.
inline constexpr std::size_t kBlockRows = 16;
inline constexpr std::size_t kGroupDims = 4;
inline constexpr std::size_t kGroups = kEmbeddingSize / kGroupDims;
inline constexpr std::size_t kGroupBytes = kBlockRows * kGroupDims;
inline constexpr std::size_t kBlockBytes = kBlockRows * kEmbeddingSize;
// A row's code c in [-127, 127] is stored as c + kCodeOffset in [1, 255]:
// VNNI multiplies unsigned by signed bytes.
inline constexpr int kCodeOffset = 128;
// Faces one pass serves (registers: 4 accumulators per face in AVX2).
inline constexpr std::size_t kMaxFaces = 4;

inline std::size_t CodeIndex(std::size_t row, std::size_t dim) {
  return (row / kBlockRows) * kBlockBytes + (dim / kGroupDims) * kGroupBytes +
         (row % kBlockRows) * kGroupDims + dim % kGroupDims;
}

// The 8-bit copy as the kernels read it; the per-row arrays cover whole blocks.
struct QuantizedRows {
  const std::uint8_t* codes = nullptr;
  const float* squared_norm = nullptr;
  const float* twice_scale = nullptr;
  const float* twice_error_norm = nullptr;
  const float* twice_code_norm = nullptr;
  std::size_t blocks = 0;
};

// A face quantized for a kernel: q ~ scale * codes.
struct Query {
  alignas(64) std::array<std::int8_t, kEmbeddingSize> codes{};
  // kCodeOffset * sum(codes): what the rows' offset adds to a dot product.
  std::int32_t offset = 0;
  float scale = 0.0f;
  float squared_norm = 0.0f;  // ||q||^2
  float norm = 0.0f;          // ||q||, rounded up
  float error_norm = 0.0f;    // ||q - scale * codes||, rounded up
  // Rows whose lower end exceeds this (a squared distance) are not wanted.
  float prune = std::numeric_limits<float>::infinity();
};

struct Candidate {
  std::uint32_t row = 0;
  float lower = 0.0f;
};

struct Result {
  // Ascending row; a superset of the wanted rows (see Mode).
  std::vector<Candidate> candidates;
  // The least upper end over all rows.
  float min_upper = std::numeric_limits<float>::infinity();
};

enum class Mode {
  // Wanted: lower <= min(prune, min_upper). Rows above a running minimum
  // are left out as the pass goes; the caller filters by the final one.
  kNearest,
  // Wanted: lower <= prune.
  kWithinPrune,
};

// The largest code magnitude of a face for each kernel: SSSE3's and AVX2's maddubs adds
// two u8 x s8 products into a saturating int16, so 255 * 63 * 2 = 32130 is
// the most that fits; VNNI and portable C++ add into int32 and take 127.
inline constexpr int kMaxQueryCode = 127;
inline constexpr int kMaxQueryCodeMaddubs = 63;

// faces.size() == results.size() <= kMaxFaces. Appends to results[f].
void ScanPortable(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
                  std::span<Result> results);
void ScanSsse3(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
               std::span<Result> results);
void ScanAvx2(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
              std::span<Result> results);
void ScanAvx512Vnni(const QuantizedRows& rows, std::span<const Query> faces, Mode mode,
                    std::span<Result> results);

}  // namespace pmf::face_gallery::scan
