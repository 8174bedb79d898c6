// The face gallery's embeddings as one matrix: row r is a dlib descriptor
// owned by identity owner(r) (an index the caller keeps dense), and the two
// searches Gallery matches with, exact at a fleet's 100,000 identities x 5
// embeddings (issue 22).
//
// A float scan of 500,000 rows reads 256 MB per face (~10 ms here). The
// matrix keeps a second copy quantized to 8 bits per value (64 MB, one scale
// per row) and scans that first, with integer dot products (AVX-512 VNNI,
// AVX2, SSSE3 or portable C++, picked at run time: the build is baseline
// x86-64).
// The quantized distance of each row comes with a proven bound on its error
// (embedding_matrix.cc derives it), so the rows that may still be the answer
// are known; those alone are scanned again in float with SquaredDistance, the
// function of the plain scan. Results are the float scan's, bit for bit:
// the same row (the lowest on ties), the same distance.
//
// How many rows are scanned again depends on the data: the rows within the
// error bound (~0.06 in squared distance for dlib's rows) of the nearest
// or of the distance limit. The first pass costs the same whatever the data.
//
// Not thread-safe for changes; const calls may run concurrently (Gallery's
// shared lock). Rows keep the order they were appended in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pmf/face_gallery/embedding.h"

namespace pmf::face_gallery {

class EmbeddingMatrix {
 public:
  // How the first pass runs.
  enum class Kernel {
    kFloatScan,   // no first pass: every row in float (the scan of before)
    kPortable,    // 8-bit first pass in plain C++
    kSsse3,       // 8-bit first pass with SSSE3 (x86-64 without AVX2: Atom, Celeron)
    kAvx2,        // 8-bit first pass with AVX2 and FMA (x86-64 since 2013)
    kAvx512Vnni,  // 8-bit first pass with AVX-512 VNNI dot products
  };
  // Whether this CPU (and OS) runs `kernel`.
  static bool Supported(Kernel kernel);
  // The fastest supported kernel.
  static Kernel BestKernel();
  static std::string_view KernelName(Kernel kernel);

  // `kernel` when Supported, else BestKernel().
  explicit EmbeddingMatrix(Kernel kernel = BestKernel());

  Kernel kernel() const { return kernel_; }
  std::size_t rows() const { return owners_.size(); }
  std::size_t owner(std::size_t row) const { return owners_[row]; }
  // kEmbeddingSize floats.
  const float* row(std::size_t row) const { return values_.data() + row * kEmbeddingSize; }

  void Reserve(std::size_t rows);
  // A new last row.
  void Append(const Embedding& e, std::size_t owner);
  // Drops every row whose owner o has erased[o] (erased.size() > every
  // owner) and renumbers the others' owners as their list is compacted:
  // owner o becomes the number of owners below o that are not erased.
  void EraseOwners(const std::vector<bool>& erased);
  // Every row of `from` now belongs to `to` (a merge of two identities).
  void ReassignOwner(std::size_t from, std::size_t to);

  // What a search did, for benchmarks and tests.
  struct SearchStats {
    std::size_t rescanned_rows = 0;  // rows scanned again in float
  };

  struct Hit {
    std::size_t row = 0;
    std::size_t owner = 0;
    float distance = 0.0f;  // L2: std::sqrt(SquaredDistance(q, row))
  };
  // The row nearest to `q` (the lowest of equals), when at most
  // `max_distance` away: the float scan's answer. nullopt for an empty
  // matrix, a farther nearest row, or a `q` whose distances are NaN or
  // infinite. A finite `max_distance` lets the first pass discard more rows.
  std::optional<Hit> Nearest(const Embedding& q,
                             float max_distance = std::numeric_limits<float>::infinity(),
                             SearchStats* stats = nullptr) const;

  struct OwnerHit {
    std::size_t owner = 0;
    float distance = 0.0f;  // L2 to the owner's nearest row
  };
  // For each face f: every owner o with !skip_owner[o] whose nearest row is
  // at most max_distance[f] away, ascending owner, with the distance a float
  // scan of the owner's rows gives. skip_owner.size() > every owner;
  // max_distance.size() == faces.size(). One first pass serves up to four
  // faces.
  std::vector<std::vector<OwnerHit>> NearestPerOwner(std::span<const Embedding> faces,
                                                     std::span<const float> max_distance,
                                                     const std::vector<bool>& skip_owner,
                                                     SearchStats* stats = nullptr) const;

 private:
  struct RowQuantization;

  // 16 more rows of padding: rows the first pass never keeps (past the last
  // row, or one it cannot take): see PadRow.
  void AppendBlock();
  void WriteRow(std::size_t row, const RowQuantization& q);
  void PadRow(std::size_t row);
  void MoveRow(std::size_t from, std::size_t to);
  // Rows to scan in float, ascending; nullopt: every row.
  using RowList = std::optional<std::vector<std::uint32_t>>;
  // The first pass's rows that may be within `prune` (squared) of `faces`
  // (nearest_only: and may be the nearest), plus the rows it skips; every
  // row for a face the first pass cannot take (not finite, extreme values)
  // or with the float-scan kernel.
  std::vector<RowList> RowsToRescan(std::span<const Embedding> faces, std::span<const float> prune,
                                    bool nearest_only) const;
  // NearestPerOwner's answer for one face over `rows`, or over every row.
  std::vector<OwnerHit> OwnersWithin(const Embedding& face, const std::vector<std::uint32_t>& rows,
                                     float max_distance, const std::vector<bool>& skip_owner) const;
  std::vector<OwnerHit> OwnersWithin(const Embedding& face, float max_distance,
                                     const std::vector<bool>& skip_owner) const;

  Kernel kernel_;
  std::vector<float> values_;  // row r at [r * kEmbeddingSize, +kEmbeddingSize)
  std::vector<std::size_t> owners_;
  // The 8-bit copy in blocks of 16 rows (embedding_scan.h has the layout),
  // and per row (padded to whole blocks) what the error bound needs.
  std::vector<std::uint8_t> codes_;
  std::vector<float> squared_norm_;      // ||x||^2; +inf: a row the first pass skips
  std::vector<float> twice_scale_;       // 2 s (x ~ s * code)
  std::vector<float> twice_error_norm_;  // 2 ||x - s * code||, rounded up
  std::vector<float> twice_code_norm_;   // 2 ||s * code||, rounded up
  // Rows the first pass cannot take (values beyond its safe range), always
  // scanned in float; ascending. Never seen with real descriptors.
  std::vector<std::uint32_t> unquantized_rows_;
};

}  // namespace pmf::face_gallery
