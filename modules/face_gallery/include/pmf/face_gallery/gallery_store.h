// Where the face gallery keeps its identities and embeddings: the interface
// under Gallery. Gallery keeps the matching index in memory and calls this to
// make every change durable before it changes that index. Implementations:
// SqliteGalleryStore (one file, the embedded default); a shared PostgreSQL
// store is issue 22's. Same semantics and error codes for each: NotFound for
// an unknown id, DataLoss for damaged rows, FailedPrecondition for a store
// that is not a gallery or is held by another process.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/embedding.h"
#include "pmf/face_gallery/identity.h"

namespace pmf::face_gallery {

struct StoredEmbedding {
  std::string identity_id;
  Embedding vector{};
};

class GalleryStore {
 public:
  virtual ~GalleryStore() = default;

  // Names the store in messages (a path; never a password).
  virtual std::string Describe() const = 0;

  // Every identity in creation order, `embeddings` counted from the rows.
  virtual core::StatusOr<std::vector<Identity>> LoadIdentities() = 0;
  // Every embedding in insertion order.
  virtual core::StatusOr<std::vector<StoredEmbedding>> LoadEmbeddings() = 0;

  // One transaction: the identity row and, when `embedding` is not null, one
  // embedding row with `thumbnail_jpeg` (may be empty) seen at `seen_ms`.
  virtual core::Status Insert(const Identity& identity, const Embedding* embedding,
                              std::string_view thumbnail_jpeg, std::int64_t seen_ms) = 0;
  // One transaction: the identity's name and last_seen_ms and, when
  // `embedding` is not null, one more embedding row. NotFound when no row
  // has identity.id.
  virtual core::Status Update(const Identity& identity, const Embedding* embedding,
                              std::string_view thumbnail_jpeg, std::int64_t seen_ms) = 0;
  // One transaction: the identity and all its embedding and thumbnail rows.
  // NotFound when no row has `id`.
  virtual core::Status Delete(std::string_view id) = 0;
  // After Deletes: erases what the store keeps of deleted rows outside its
  // live tables (a log, freed pages), so a forgotten face leaves no trace.
  virtual core::Status EraseDeletedTraces() = 0;
};

}  // namespace pmf::face_gallery
