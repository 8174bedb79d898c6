// The store under the gallery tests: the same tests run over SQLite (binary
// identity_test, label unit) and over a real PostgreSQL (binary
// gallery_postgres_test, label postgres; or PMF_TEST_GALLERY_STORE=postgres
// for any binary, =sqlite to force SQLite). With PostgreSQL one test server
// runs per process and each gallery path gets its own database, created
// empty when the process first uses the path (and again after FreshDir), so
// a reopen finds what the test wrote and a forked child shares its parent's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/face_gallery/gallery_store.h"

namespace pmf::store::testing {
class PostgresServer;
}  // namespace pmf::store::testing

namespace pmf::face_gallery::testing {

// Set by the binary: postgres_default_on.cc or postgres_default_off.cc.
extern const bool kPostgresByDefault;

bool UsePostgres();
// This process's test server, started at first use; nullptr (and a gtest
// failure) when it cannot start.
store::testing::PostgresServer* SharedPostgres();
// The conninfo of the database for the gallery at `path`, created now when
// this process has not used the path since its FreshDir.
std::string PostgresUrlFor(const std::filesystem::path& path);
// Forgets which paths under `dir` have databases (FreshDir calls it).
void ForgetDatabasesUnder(const std::filesystem::path& dir);

// The store for the gallery at `path`: SQLite at `path`, or its database.
core::StatusOr<std::unique_ptr<GalleryStore>> OpenTestStore(const std::filesystem::path& path);
// Gallery::Open(config, OpenTestStore(config.path)).
core::StatusOr<std::unique_ptr<Gallery>> OpenTestGallery(const GalleryConfig& config);

// SQL on the store behind `path`, for checking what is stored (SQLite: only
// while no Gallery holds the file). The statements the tests use are the
// same in both dialects; a gtest failure on error.
class RawStore {
 public:
  explicit RawStore(const std::filesystem::path& path) : RawStore(path, UsePostgres()) {}
  RawStore(const std::filesystem::path& path, bool postgres);
  ~RawStore();
  RawStore(const RawStore&) = delete;
  RawStore& operator=(const RawStore&) = delete;

  std::int64_t QueryInt(const std::string& sql);   // -1 on error
  std::string QueryBytes(const std::string& sql);  // TEXT or BLOB/BYTEA; "" on error
  bool Exec(const std::string& sql);               // several statements allowed
  // A literal for `bytes` as a BLOB (x'..') or BYTEA ('\x..'::bytea).
  std::string BlobLiteral(std::string_view bytes) const;
  // SQLite: PRAGMA integrity_check is "ok". PostgreSQL: amcheck-free, so the
  // foreign keys are checked by a query: no embedding without its identity.
  bool IntegrityOk();
  // PostgreSQL: CHECKPOINT, so the table files hold what the buffers hold.
  void FlushToDisk();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The files a store keeps its rows in, for raw scans: SQLite's file and its
// -wal/-shm/-journal; PostgreSQL's data folder but pg_wal (WalFiles).
std::vector<std::filesystem::path> StoreFiles(const std::filesystem::path& path);
// PostgreSQL's pg_wal segments (none for SQLite).
std::vector<std::filesystem::path> WalFiles();

}  // namespace pmf::face_gallery::testing
