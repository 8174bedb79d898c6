// The face gallery's shared store (issue 22): one PostgreSQL database that a
// fleet of pmf-servers reads and writes, behind GalleryStore.
//
// Schema (kPostgresSchemaVersion and kPostgresApplication in gallery_meta, so
// another program's database is not taken for a gallery):
//   gallery_meta(one row: application, schema_version, last_seq,
//                pruned_through, auto_learn)
//   identities(id TEXT PRIMARY KEY, name, first_seen_ms, last_seen_ms,
//              auto_learned, pos: creation order)
//   embeddings(id BIGINT identity: insertion order, identity_id REFERENCES
//              identities ON DELETE CASCADE, vector BYTEA (128 float32
//              little-endian, as SQLite's), thumbnail BYTEA, seen_ms),
//              hash-partitioned by identity_id into 64 tables
//   gallery_changes(seq PRIMARY KEY, kind, identity_id, embedding_id,
//                   merged_into, auto_learn): the change log
//
// Change sequence: every write transaction first adds its number of changes
// to gallery_meta.last_seq (UPDATE ... RETURNING); the row lock that UPDATE
// takes is held to COMMIT, so writers of the whole fleet are serialized
// there and seq order is commit order: a reader that saw seq N committed has
// seen every smaller one. (The design asked for pg_advisory_xact_lock first;
// the counter row's own lock is that lock, one round trip fewer.) The same
// transaction writes the change rows and NOTIFYs kNotifyChannel (delivered
// at COMMIT) with the last seq as payload.
//
// Connections: one for every call but WaitForChange (Gallery's lock keeps
// them one at a time), one that LISTENs for WaitForChange (its own thread).
// Both reconnect lazily, at most every kReconnectInterval, so a write while
// the database is down fails within ms with Unavailable naming Describe()
// instead of holding Gallery's lock; a reconnect checks the schema again.
//
// Forgetting: Delete removes the change rows that name the id (only the
// kForget row stays: the random id, no name, face or time) and
// EraseDeletedTraces rewrites identities and the embeddings partitions this
// object's deletes touched (VACUUM FULL): plain VACUUM leaves deleted
// tuples' bytes in the pages' free space (measured by
// tests/face_gallery/postgres_store_disk_test.cc). See the .cc for what WAL,
// archives and replicas keep.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery_store.h"
#include "pmf/postgres/conninfo.h"

namespace pmf::pg {
class Session;
}  // namespace pmf::pg

namespace pmf::face_gallery {

inline constexpr int kPostgresSchemaVersion = 1;
// gallery_meta.application of a pmf face gallery (SQLite's application_id).
inline constexpr std::string_view kPostgresApplication = "pmf face gallery";
// LISTEN/NOTIFY channel of gallery changes; the payload is the last seq.
inline constexpr std::string_view kNotifyChannel = "pmf_gallery";

// Change rows kept (older ones are pruned; a server further behind reloads).
// A fleet learning a few faces a second writes ~100,000 changes in most of a
// day, and a server away that long reloads anyway; the rows are ~100 bytes,
// so the log stays ~10 MB.
inline constexpr std::int64_t kChangeLogRows = 100'000;

struct PostgresStoreOptions {
  std::int64_t change_log_rows = kChangeLogRows;  // tests lower it to see pruning
  // Changes one ChangesSince returns at most (Gallery asks again from
  // last_seq); bounds the memory and the time under Gallery's lock.
  int change_batch = 1000;
};

class PostgresGalleryStore final : public GalleryStore {
 public:
  // `url`: a libpq URI (postgresql://user@host:port/db?...) or key=value
  // conninfo; InvalidArgument for one libpq cannot parse. Connects and
  // creates the schema if missing: FailedPrecondition for a database that
  // holds another program's tables or a newer schema. A database that cannot
  // be reached is not an error here (the server must start and recover by
  // itself): Health() and every call say Unavailable until one reconnects.
  static core::StatusOr<std::unique_ptr<PostgresGalleryStore>> Open(
      std::string url, PostgresStoreOptions options = {});
  ~PostgresGalleryStore() override;
  PostgresGalleryStore(const PostgresGalleryStore&) = delete;
  PostgresGalleryStore& operator=(const PostgresGalleryStore&) = delete;

  // The URL without its password.
  std::string Describe() const override { return describe_; }
  bool shared() const override { return true; }

  // One REPEATABLE READ read-only transaction, embeddings in binary format.
  core::StatusOr<GallerySnapshot> Load() override;
  core::Status Insert(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms) override;
  core::Status Update(const Identity& identity, const Embedding* embedding,
                      std::string_view thumbnail_jpeg, std::int64_t seen_ms) override;
  core::StatusOr<StoredThumbnail> NewestThumbnail(std::string_view id) override;
  core::Status Delete(std::string_view id) override;
  core::Status Merge(std::string_view keep, std::string_view drop) override;
  // TRUNCATE (new files: no dead tuples) and one kWipe change; the log before
  // it goes too (a reader from before applies the wipe and needs nothing older).
  core::Status Wipe() override;
  // VACUUM FULL of identities and of the embeddings partitions this object's
  // Delete and Merge calls touched (with their TOAST tables and indexes).
  // Another server's deletes are erased by that server's call.
  core::Status EraseDeletedTraces() override;
  core::Status SetAutoLearn(bool on) override;
  // Joins the change rows with the rows as they are now: kIdentity's
  // `identity` (embeddings 0: its kEmbedding changes count them) and
  // kEmbedding's vector, nullopt when deleted since. kEmbedding names the
  // embedding's owner now, so after a Merge it names `keep`. reload_needed
  // also when `seq` is beyond the database's last seq (another database).
  core::StatusOr<ChangeBatch> ChangesSince(std::int64_t seq) override;
  // True at once on (re)connecting the listener too: notifications may have
  // been missed while it was away.
  core::StatusOr<bool> WaitForChange(std::chrono::milliseconds timeout) override;
  core::Status Health() const override;

 private:
  using Clock = std::chrono::steady_clock;
  using ConnInfo = pg::ConnInfo;

  PostgresGalleryStore(ConnInfo conninfo, std::string describe, PostgresStoreOptions options);

  // The session for a call: connected (and the schema checked) now, or
  // Unavailable when the database cannot be reached or was tried too recently.
  core::StatusOr<pg::Session*> Session();
  // Connects with the store's connection options.
  core::StatusOr<std::unique_ptr<pg::Session>> Connect() const;
  // Records the outcome of a call in Health() and drops a broken session.
  core::Status Note(core::Status status);
  void SetHealth(const core::Status& status);

  // BEGIN; `changes` seq numbers; body(session, first seq); NOTIFY; COMMIT;
  // the seqs are then this object's own (ChangesSince leaves them out).
  template <typename Body>
  core::Status WriteTransaction(int changes, Body body);
  core::Status Prune(pg::Session& session, std::int64_t last_seq, int changes);

  // WaitForChange's listener, connected and LISTENing, or Unavailable.
  core::Status ListenerReady();
  // True when notifications were queued (and consumed).
  bool DrainNotifications();

  const ConnInfo conninfo_;
  const std::string describe_;
  const PostgresStoreOptions options_;

  std::unique_ptr<pg::Session> session_;
  Clock::time_point next_connect_{};
  core::Status connect_error_;
  // Seqs of this object's commits not yet passed by ChangesSince.
  std::set<std::int64_t> own_seqs_;
  // embeddings partitions with rows this object deleted or moved since its
  // last EraseDeletedTraces.
  std::set<std::string> dirty_partitions_;

  std::unique_ptr<pg::Session> listener_;  // WaitForChange's thread only
  Clock::time_point next_listen_connect_{};

  mutable std::mutex health_mutex_;
  core::Status health_;  // guarded by health_mutex_
};

}  // namespace pmf::face_gallery
