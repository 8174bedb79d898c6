// The face gallery's embedded store (the default, GalleryStore): one SQLite
// file, its schema, pragmas and one transaction per mutation.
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
#include "pmf/face_gallery/gallery_store.h"

struct sqlite3;

namespace pmf::face_gallery {

inline constexpr int kSchemaVersion = 1;
// "PMFG" in ASCII.
inline constexpr std::int32_t kApplicationId = 0x504d4647;

class SqliteGalleryStore final : public GalleryStore {
 public:
  // Creates the parent directories and the schema, or checks the schema of an
  // existing file. DataLoss for a file that is not SQLite or is corrupt,
  // FailedPrecondition for another program's database, a newer schema or a
  // file another process holds open.
  static core::StatusOr<std::unique_ptr<SqliteGalleryStore>> Open(
      const std::filesystem::path& path);
  ~SqliteGalleryStore() override;
  SqliteGalleryStore(const SqliteGalleryStore&) = delete;
  SqliteGalleryStore& operator=(const SqliteGalleryStore&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // The file's path.
  std::string Describe() const override { return path_.string(); }

  // GalleryStore, each mutation one SQLite transaction.
  core::StatusOr<GallerySnapshot> Load() override;
  core::Status Insert(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms) override;
  core::Status Update(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms) override;
  core::StatusOr<StoredThumbnail> NewestThumbnail(std::string_view id) override;
  core::Status Delete(std::string_view id) override;
  core::Status Merge(std::string_view keep, std::string_view drop) override;
  core::Status Wipe() override;
  // Copies the WAL into the file and truncates it to zero bytes, so no page
  // from before a Delete survives in the WAL.
  core::Status EraseDeletedTraces() override;

  // This process is the file's only writer (locking_mode=EXCLUSIVE): there is
  // no switch to share, no change by others to follow and no connection to
  // lose.
  core::Status SetAutoLearn(bool /*on*/) override { return absl::OkStatus(); }
  core::StatusOr<ChangeBatch> ChangesSince(std::int64_t seq) override {
    return ChangeBatch{.changes = {}, .last_seq = seq, .reload_needed = false};
  }
  core::StatusOr<bool> WaitForChange(std::chrono::milliseconds timeout) override;
  core::Status Health() const override { return absl::OkStatus(); }

 private:
  core::StatusOr<std::vector<Identity>> LoadIdentities();
  core::StatusOr<std::vector<StoredEmbedding>> LoadEmbeddings();

  SqliteGalleryStore(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}

  std::filesystem::path path_;
  sqlite3* db_;  // owned; closed by the destructor
};

}  // namespace pmf::face_gallery
