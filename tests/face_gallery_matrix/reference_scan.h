// What EmbeddingMatrix must answer, computed the way Gallery did before it
// (a float scan of every row with SquaredDistance).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "pmf/face_gallery/embedding.h"
#include "pmf/face_gallery/embedding_matrix.h"

namespace pmf::face_gallery {

class ReferenceScan {
 public:
  void Append(const Embedding& e, std::size_t owner) {
    rows_.push_back(e);
    owners_.push_back(owner);
  }
  std::size_t rows() const { return rows_.size(); }
  std::size_t owner(std::size_t r) const { return owners_[r]; }
  const Embedding& row(std::size_t r) const { return rows_[r]; }

  // Gallery::NearestLocked before EmbeddingMatrix, then the limit as Find.
  std::optional<EmbeddingMatrix::Hit> Nearest(const Embedding& q, float max_distance) const {
    float best = std::numeric_limits<float>::infinity();
    std::size_t best_row = 0;
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const float d = SquaredDistance(q.data(), rows_[r].data());
      if (d < best) {
        best = d;
        best_row = r;
      }
    }
    if (!(best < std::numeric_limits<float>::infinity())) return std::nullopt;
    const float distance = std::sqrt(best);
    if (!(distance <= max_distance)) return std::nullopt;
    return EmbeddingMatrix::Hit{best_row, owners_[best_row], distance};
  }

  // Gallery::CandidatesLocked before EmbeddingMatrix, one limit per face.
  std::vector<std::vector<EmbeddingMatrix::OwnerHit>> NearestPerOwner(
      const std::vector<Embedding>& faces, const std::vector<float>& max_distance,
      const std::vector<bool>& skip) const {
    const std::size_t n = skip.size();
    std::vector<float> nearest(faces.size() * n, std::numeric_limits<float>::infinity());
    // An owner without rows (or skipped) has no nearest row, even for an
    // infinite limit (which the gallery never asks with).
    std::vector<bool> has_rows(n, false);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      if (skip[owners_[r]]) continue;
      has_rows[owners_[r]] = true;
      for (std::size_t f = 0; f < faces.size(); ++f) {
        float& best = nearest[f * n + owners_[r]];
        best = std::min(best, SquaredDistance(faces[f].data(), rows_[r].data()));
      }
    }
    std::vector<std::vector<EmbeddingMatrix::OwnerHit>> hits(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) {
      for (std::size_t o = 0; o < n; ++o) {
        const float distance = std::sqrt(nearest[f * n + o]);
        if (has_rows[o] && distance <= max_distance[f]) hits[f].push_back({o, distance});
      }
    }
    return hits;
  }

  void EraseOwners(const std::vector<bool>& erased) {
    std::vector<std::size_t> new_owner(erased.size());
    std::size_t kept = 0;
    for (std::size_t o = 0; o < erased.size(); ++o) {
      if (!erased[o]) new_owner[o] = kept++;
    }
    std::vector<Embedding> rows;
    std::vector<std::size_t> owners;
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      if (erased[owners_[r]]) continue;
      rows.push_back(rows_[r]);
      owners.push_back(new_owner[owners_[r]]);
    }
    rows_ = std::move(rows);
    owners_ = std::move(owners);
  }

  void ReassignOwner(std::size_t from, std::size_t to) {
    std::replace(owners_.begin(), owners_.end(), from, to);
  }

 private:
  std::vector<Embedding> rows_;
  std::vector<std::size_t> owners_;
};

}  // namespace pmf::face_gallery
