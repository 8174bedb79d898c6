// The face gallery's SQLite file: schema, pragmas and one transaction per
// mutation. Gallery keeps the matching index in memory and calls this to make
// every change durable before it changes that index.
//
// Schema (version kSchemaVersion in PRAGMA user_version, kApplicationId in
// PRAGMA application_id so another program's SQLite file is not taken for a
// gallery):
//   identities(id TEXT PRIMARY KEY, name TEXT, first_seen_ms INTEGER,
//              last_seen_ms INTEGER, auto_learned INTEGER)
//   embeddings(id INTEGER PRIMARY KEY,
//              identity_id TEXT REFERENCES identities ON DELETE CASCADE,
//              vector BLOB (128 float32 little-endian), thumbnail BLOB, seen_ms INTEGER)
//
// Durability: WAL with synchronous=FULL, so a commit is fsynced before it
// returns and survives a killed process and a power cut. Forgetting: with
// secure_delete=ON SQLite zeroes deleted cells and freed pages, and Delete is
// followed by a TRUNCATE checkpoint so the WAL keeps no pre-delete page.
// locking_mode=EXCLUSIVE: the file is held for the store's lifetime, because
// Gallery's in-memory index is only right while it is the only writer; a
// second server on the same file fails to open instead of diverging.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/embedding.h"
#include "pmf/face_gallery/identity.h"

struct sqlite3;

namespace pmf::face_gallery {

inline constexpr int kSchemaVersion = 1;
// "PMFG" in ASCII.
inline constexpr std::int32_t kApplicationId = 0x504d4647;

struct StoredEmbedding {
  std::string identity_id;
  Embedding vector{};
};

class GalleryStore {
 public:
  // Creates the parent directories and the schema, or checks the schema of an
  // existing file. DataLoss for a file that is not SQLite or is corrupt,
  // FailedPrecondition for another program's database, a newer schema or a
  // file another process holds open.
  static core::StatusOr<std::unique_ptr<GalleryStore>> Open(const std::filesystem::path& path);
  ~GalleryStore();
  GalleryStore(const GalleryStore&) = delete;
  GalleryStore& operator=(const GalleryStore&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Every identity in creation order, `embeddings` counted from the rows.
  core::StatusOr<std::vector<Identity>> LoadIdentities();
  // Every embedding in insertion order.
  core::StatusOr<std::vector<StoredEmbedding>> LoadEmbeddings();

  // One transaction: the identity row and, when `embedding` is not null, one
  // embedding row with `thumbnail_jpeg` (may be empty) seen at `seen_ms`.
  core::Status Insert(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms);
  // One transaction: the identity's name and last_seen_ms and, when
  // `embedding` is not null, one more embedding row. NotFound when no row
  // has identity.id.
  core::Status Update(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms);
  // One transaction: the identity and all its embedding and thumbnail rows.
  // NotFound when no row has `id`.
  core::Status Delete(std::string_view id);
  // Copies the WAL into the file and truncates it to zero bytes (after Delete,
  // so no old page survives in the WAL).
  core::Status TruncateWal();

 private:
  GalleryStore(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}

  std::filesystem::path path_;
  sqlite3* db_;  // owned; closed by the destructor
};

}  // namespace pmf::face_gallery
