#include "pmf/face_gallery/sqlite_gallery_store.h"

#include <sqlite3.h>

#include <system_error>
#include <thread>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace pmf::face_gallery {
namespace {

constexpr const char* kCreateSchema = R"sql(
CREATE TABLE identities(
  id TEXT PRIMARY KEY NOT NULL,
  name TEXT NOT NULL DEFAULT '',
  first_seen_ms INTEGER NOT NULL,
  last_seen_ms INTEGER NOT NULL,
  auto_learned INTEGER NOT NULL);
CREATE TABLE embeddings(
  id INTEGER PRIMARY KEY,
  identity_id TEXT NOT NULL REFERENCES identities(id) ON DELETE CASCADE,
  vector BLOB NOT NULL CHECK(length(vector) = 512),
  thumbnail BLOB,
  seen_ms INTEGER NOT NULL);
CREATE INDEX embeddings_by_identity ON embeddings(identity_id);
)sql";

// [ms] How long a statement waits for a lock. Only another process opening
// the same file can hold one (this store keeps it exclusively), so a short
// wait turns "two servers on one gallery" into a prompt error.
constexpr int kBusyTimeoutMs = 1000;

// The Status code for an SQLite result code.
absl::StatusCode CodeFor(int rc) {
  switch (rc & 0xff) {
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return absl::StatusCode::kDataLoss;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_READONLY:
    case SQLITE_AUTH:
      return absl::StatusCode::kFailedPrecondition;
    case SQLITE_FULL:
    case SQLITE_NOMEM:
      return absl::StatusCode::kResourceExhausted;
    default:
      return absl::StatusCode::kInternal;
  }
}

// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement() = default;
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  sqlite3_stmt** out() { return &stmt_; }

  int BindText(int index, std::string_view text) {
    return sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                             SQLITE_TRANSIENT);
  }
  int BindBlob(int index, std::string_view bytes) {
    // A zero-length blob rather than NULL, so "no thumbnail" reads back as "".
    return sqlite3_bind_blob(stmt_, index, bytes.empty() ? "" : bytes.data(),
                             static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  }
  int BindInt64(int index, std::int64_t value) { return sqlite3_bind_int64(stmt_, index, value); }
  int Step() { return sqlite3_step(stmt_); }

  std::string_view ColumnBytes(int column) const {
    const void* data = sqlite3_column_blob(stmt_, column);
    const int size = sqlite3_column_bytes(stmt_, column);
    if (data == nullptr) return {};
    return {static_cast<const char*>(data), static_cast<std::size_t>(size)};
  }
  std::int64_t ColumnInt64(int column) const { return sqlite3_column_int64(stmt_, column); }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

// The connection and its file name, for errors that say which file failed.
class Connection {
 public:
  Connection(sqlite3* db, const std::filesystem::path& path) : db_(db), path_(path) {}

  core::Status Error(int rc, std::string_view what) const {
    std::string hint;
    if (CodeFor(rc) == absl::StatusCode::kDataLoss) {
      hint = "; the file is not a face gallery or is damaged: move it away to start an empty one";
    } else if ((rc & 0xff) == SQLITE_BUSY) {
      hint = "; another process has this face gallery open";
    }
    return core::Status(CodeFor(rc), absl::StrCat(path_.string(), ": ", std::string(what), ": ",
                                                  sqlite3_errmsg(db_), hint));
  }

  core::Status Exec(const char* sql) const {
    const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) return Error(rc, sql);
    return absl::OkStatus();
  }

  core::Status Prepare(const char* sql, Statement& statement) const {
    const int rc = sqlite3_prepare_v2(db_, sql, -1, statement.out(), nullptr);
    if (rc != SQLITE_OK) return Error(rc, sql);
    return absl::OkStatus();
  }

  // Runs a statement that returns no rows; `rc` is the result of its binds.
  core::Status Run(Statement& statement, int rc, std::string_view what) const {
    if (rc == SQLITE_OK) rc = statement.Step();
    if (rc != SQLITE_DONE) return Error(rc, what);
    return absl::OkStatus();
  }

  // The one row, one column result of `sql` (a PRAGMA or a count) as text.
  core::StatusOr<std::string> QueryText(const char* sql) const {
    Statement statement;
    PMF_RETURN_IF_ERROR(Prepare(sql, statement));
    const int rc = statement.Step();
    if (rc != SQLITE_ROW) return Error(rc == SQLITE_DONE ? SQLITE_ERROR : rc, sql);
    return std::string(statement.ColumnBytes(0));
  }

  core::StatusOr<std::int64_t> QueryInt(const char* sql) const {
    Statement statement;
    PMF_RETURN_IF_ERROR(Prepare(sql, statement));
    const int rc = statement.Step();
    if (rc != SQLITE_ROW) return Error(rc == SQLITE_DONE ? SQLITE_ERROR : rc, sql);
    return statement.ColumnInt64(0);
  }

  // BEGIN IMMEDIATE, `body`, COMMIT; ROLLBACK when the body or COMMIT fails.
  // IMMEDIATE takes the write lock up front, so the body never meets BUSY
  // halfway through.
  template <typename Body>
  core::Status Transaction(Body body) const {
    PMF_RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE"));
    core::Status status = body();
    if (status.ok()) status = Exec("COMMIT");
    if (!status.ok()) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    return status;
  }

  int Changes() const { return sqlite3_changes(db_); }

 private:
  sqlite3* db_;
  const std::filesystem::path& path_;
};

// Pragmas, in this order: locking_mode before journal_mode so the WAL index
// lives in process memory (no -shm file) and the file stays locked.
core::Status Configure(const Connection& db) {
  PMF_RETURN_IF_ERROR(db.Exec("PRAGMA locking_mode=EXCLUSIVE"));
  // The first statement that reads the file: garbage fails here as NOTADB.
  PMF_ASSIGN_OR_RETURN(std::string journal_mode, db.QueryText("PRAGMA journal_mode=WAL"));
  if (journal_mode != "wal") {
    return absl::FailedPreconditionError(
        absl::StrCat("face gallery cannot use WAL journaling (got \"", journal_mode, "\")"));
  }
  PMF_RETURN_IF_ERROR(db.Exec("PRAGMA synchronous=FULL"));
  PMF_RETURN_IF_ERROR(db.Exec("PRAGMA foreign_keys=ON"));
  PMF_RETURN_IF_ERROR(db.Exec("PRAGMA secure_delete=ON"));
  // Cheap next to loading every embedding, and a damaged page then fails the
  // open with DataLoss instead of a later write.
  PMF_ASSIGN_OR_RETURN(std::string check, db.QueryText("PRAGMA quick_check"));
  if (check != "ok") {
    return absl::DataLossError(absl::StrCat("face gallery is damaged (quick_check: ", check,
                                            "); move it away to start an empty one"));
  }
  return absl::OkStatus();
}

core::Status CheckOrCreateSchema(const Connection& db) {
  return db.Transaction([&]() -> core::Status {
    PMF_ASSIGN_OR_RETURN(std::int64_t application_id, db.QueryInt("PRAGMA application_id"));
    PMF_ASSIGN_OR_RETURN(std::int64_t version, db.QueryInt("PRAGMA user_version"));
    PMF_ASSIGN_OR_RETURN(std::int64_t objects, db.QueryInt("SELECT count(*) FROM sqlite_schema"));
    if (application_id == 0 && version == 0 && objects == 0) {
      PMF_RETURN_IF_ERROR(db.Exec(kCreateSchema));
      PMF_RETURN_IF_ERROR(db.Exec(absl::StrCat("PRAGMA application_id=", kApplicationId).c_str()));
      return db.Exec(absl::StrCat("PRAGMA user_version=", kSchemaVersion).c_str());
    }
    if (application_id != kApplicationId) {
      return absl::FailedPreconditionError(absl::StrCat(
          "SQLite file is not a pmf face gallery (application_id ", application_id, ")"));
    }
    if (version != kSchemaVersion) {
      return absl::FailedPreconditionError(absl::StrCat("face gallery has schema version ", version,
                                                        ", this build reads version ",
                                                        kSchemaVersion));
    }
    return absl::OkStatus();
  });
}

core::Status InsertEmbedding(const Connection& db, std::string_view identity_id,
                             const Embedding& embedding, std::string_view thumbnail_jpeg,
                             std::int64_t seen_ms) {
  Statement insert;
  PMF_RETURN_IF_ERROR(db.Prepare(
      "INSERT INTO embeddings(identity_id, vector, thumbnail, seen_ms) VALUES (?, ?, ?, ?)",
      insert));
  const std::string vector = EncodeEmbedding(embedding);
  int rc = insert.BindText(1, identity_id);
  if (rc == SQLITE_OK) rc = insert.BindBlob(2, vector);
  if (rc == SQLITE_OK) rc = insert.BindBlob(3, thumbnail_jpeg);
  if (rc == SQLITE_OK) rc = insert.BindInt64(4, seen_ms);
  return db.Run(insert, rc, "cannot store face embedding");
}

// Prefixes the file name to a Status made outside Connection.
core::Status WithPath(const std::filesystem::path& path, const core::Status& status) {
  if (status.ok() || absl::StartsWith(status.message(), path.string())) return status;
  return core::Status(status.code(), absl::StrCat(path.string(), ": ", status.message()));
}

}  // namespace

core::StatusOr<std::unique_ptr<SqliteGalleryStore>> SqliteGalleryStore::Open(
    const std::filesystem::path& path) {
  if (path.empty()) return absl::InvalidArgumentError("face gallery path is empty");
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) {
      return absl::FailedPreconditionError(absl::StrCat(path.string(), ": cannot create directory ",
                                                        path.parent_path().string(), ": ",
                                                        ec.message()));
    }
  }
  sqlite3* handle = nullptr;
  // FULLMUTEX: SQLite serializes the connection too, not only Gallery's lock.
  const int rc =
      sqlite3_open_v2(path.c_str(), &handle,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
  if (handle == nullptr) {
    return absl::ResourceExhaustedError(absl::StrCat(path.string(), ": cannot open: no memory"));
  }
  auto store = std::unique_ptr<SqliteGalleryStore>(new SqliteGalleryStore(path, handle));
  const Connection db(handle, store->path_);
  if (rc != SQLITE_OK) return db.Error(rc, "cannot open");
  sqlite3_extended_result_codes(handle, 1);
  sqlite3_busy_timeout(handle, kBusyTimeoutMs);
  PMF_RETURN_IF_ERROR(WithPath(path, Configure(db)));
  PMF_RETURN_IF_ERROR(WithPath(path, CheckOrCreateSchema(db)));
  return store;
}

SqliteGalleryStore::~SqliteGalleryStore() { sqlite3_close_v2(db_); }

core::StatusOr<GallerySnapshot> SqliteGalleryStore::Load() {
  GallerySnapshot snapshot;
  // No other writer: the two reads see the same file without a transaction.
  PMF_ASSIGN_OR_RETURN(snapshot.identities, LoadIdentities());
  PMF_ASSIGN_OR_RETURN(snapshot.embeddings, LoadEmbeddings());
  return snapshot;
}

core::StatusOr<std::vector<Identity>> SqliteGalleryStore::LoadIdentities() {
  const Connection db(db_, path_);
  Statement select;
  PMF_RETURN_IF_ERROR(
      db.Prepare("SELECT id, name, first_seen_ms, last_seen_ms, auto_learned,"
                 " (SELECT count(*) FROM embeddings WHERE identity_id = identities.id)"
                 " FROM identities ORDER BY rowid",
                 select));
  std::vector<Identity> identities;
  int rc;
  while ((rc = select.Step()) == SQLITE_ROW) {
    Identity& identity = identities.emplace_back();
    identity.id = select.ColumnBytes(0);
    identity.name = select.ColumnBytes(1);
    identity.first_seen_ms = select.ColumnInt64(2);
    identity.last_seen_ms = select.ColumnInt64(3);
    identity.auto_learned = select.ColumnInt64(4) != 0;
    identity.embeddings = static_cast<int>(select.ColumnInt64(5));
  }
  if (rc != SQLITE_DONE) return db.Error(rc, "cannot read identities");
  return identities;
}

core::StatusOr<std::vector<StoredEmbedding>> SqliteGalleryStore::LoadEmbeddings() {
  const Connection db(db_, path_);
  Statement select;
  PMF_RETURN_IF_ERROR(
      db.Prepare("SELECT id, identity_id, vector FROM embeddings ORDER BY id", select));
  std::vector<StoredEmbedding> embeddings;
  int rc;
  while ((rc = select.Step()) == SQLITE_ROW) {
    StoredEmbedding& stored = embeddings.emplace_back();
    stored.identity_id = select.ColumnBytes(1);
    core::StatusOr<Embedding> vector = DecodeEmbedding(select.ColumnBytes(2));
    if (!vector.ok()) {
      return absl::DataLossError(absl::StrCat(path_.string(), ": embedding row ",
                                              select.ColumnInt64(0), ": ",
                                              vector.status().message()));
    }
    stored.vector = *vector;
  }
  if (rc != SQLITE_DONE) return db.Error(rc, "cannot read face embeddings");
  return embeddings;
}

core::Status SqliteGalleryStore::Insert(const Identity& identity, const Embedding* embedding,
                                        std::string_view thumbnail_jpeg, std::int64_t seen_ms) {
  const Connection db(db_, path_);
  return db.Transaction([&]() -> core::Status {
    Statement insert;
    PMF_RETURN_IF_ERROR(
        db.Prepare("INSERT INTO identities(id, name, first_seen_ms, last_seen_ms, auto_learned)"
                   " VALUES (?, ?, ?, ?, ?)",
                   insert));
    int rc = insert.BindText(1, identity.id);
    if (rc == SQLITE_OK) rc = insert.BindText(2, identity.name);
    if (rc == SQLITE_OK) rc = insert.BindInt64(3, identity.first_seen_ms);
    if (rc == SQLITE_OK) rc = insert.BindInt64(4, identity.last_seen_ms);
    if (rc == SQLITE_OK) rc = insert.BindInt64(5, identity.auto_learned ? 1 : 0);
    PMF_RETURN_IF_ERROR(db.Run(insert, rc, "cannot store identity"));
    if (embedding == nullptr) return absl::OkStatus();
    return InsertEmbedding(db, identity.id, *embedding, thumbnail_jpeg, seen_ms);
  });
}

core::Status SqliteGalleryStore::Update(const Identity& identity, const Embedding* embedding,
                                        std::string_view thumbnail_jpeg, std::int64_t seen_ms) {
  const Connection db(db_, path_);
  return db.Transaction([&]() -> core::Status {
    Statement update;
    PMF_RETURN_IF_ERROR(
        db.Prepare("UPDATE identities SET name = ?, last_seen_ms = ? WHERE id = ?", update));
    int rc = update.BindText(1, identity.name);
    if (rc == SQLITE_OK) rc = update.BindInt64(2, identity.last_seen_ms);
    if (rc == SQLITE_OK) rc = update.BindText(3, identity.id);
    PMF_RETURN_IF_ERROR(db.Run(update, rc, "cannot update identity"));
    if (db.Changes() == 0) {
      return absl::NotFoundError(
          absl::StrCat(path_.string(), ": no face identity with id \"", identity.id, "\""));
    }
    if (embedding == nullptr) return absl::OkStatus();
    return InsertEmbedding(db, identity.id, *embedding, thumbnail_jpeg, seen_ms);
  });
}

core::StatusOr<StoredThumbnail> SqliteGalleryStore::NewestThumbnail(std::string_view id) {
  const Connection db(db_, path_);
  Statement select;
  PMF_RETURN_IF_ERROR(
      db.Prepare("SELECT thumbnail, seen_ms FROM embeddings"
                 " WHERE identity_id = ? AND length(thumbnail) > 0"
                 " ORDER BY seen_ms DESC, id DESC LIMIT 1",
                 select));
  const int bound = select.BindText(1, id);
  if (bound != SQLITE_OK) return db.Error(bound, "cannot read face thumbnail");
  const int rc = select.Step();
  if (rc == SQLITE_DONE) {
    return absl::NotFoundError(absl::StrCat(path_.string(), ": face identity \"", std::string(id),
                                            "\" has no stored face crop"));
  }
  if (rc != SQLITE_ROW) return db.Error(rc, "cannot read face thumbnail");
  return StoredThumbnail{std::string(select.ColumnBytes(0)), select.ColumnInt64(1)};
}

core::Status SqliteGalleryStore::Delete(std::string_view id) {
  const Connection db(db_, path_);
  return db.Transaction([&]() -> core::Status {
    // The cascade would delete these too; deleting them by name does not
    // depend on foreign_keys being on for this connection.
    Statement embeddings;
    PMF_RETURN_IF_ERROR(db.Prepare("DELETE FROM embeddings WHERE identity_id = ?", embeddings));
    PMF_RETURN_IF_ERROR(
        db.Run(embeddings, embeddings.BindText(1, id), "cannot delete face embeddings"));
    Statement identity;
    PMF_RETURN_IF_ERROR(db.Prepare("DELETE FROM identities WHERE id = ?", identity));
    PMF_RETURN_IF_ERROR(db.Run(identity, identity.BindText(1, id), "cannot delete identity"));
    if (db.Changes() == 0) {
      return absl::NotFoundError(
          absl::StrCat(path_.string(), ": no face identity with id \"", std::string(id), "\""));
    }
    return absl::OkStatus();
  });
}

core::Status SqliteGalleryStore::Merge(std::string_view keep, std::string_view drop) {
  const Connection db(db_, path_);
  return db.Transaction([&]() -> core::Status {
    // Both must exist: the seen times come from drop's row into keep's.
    Statement times;
    PMF_RETURN_IF_ERROR(db.Prepare(
        "UPDATE identities SET"
        " first_seen_ms = min(first_seen_ms, (SELECT first_seen_ms FROM identities WHERE id = ?1)),"
        " last_seen_ms = max(last_seen_ms, (SELECT last_seen_ms FROM identities WHERE id = ?1))"
        " WHERE id = ?2 AND EXISTS (SELECT 1 FROM identities WHERE id = ?1)",
        times));
    int rc = times.BindText(1, drop);
    if (rc == SQLITE_OK) rc = times.BindText(2, keep);
    PMF_RETURN_IF_ERROR(db.Run(times, rc, "cannot merge identities"));
    if (db.Changes() == 0) {
      return absl::NotFoundError(absl::StrCat(path_.string(), ": no face identities \"",
                                              std::string(keep), "\" and \"", std::string(drop),
                                              "\" to merge"));
    }
    Statement move;
    PMF_RETURN_IF_ERROR(
        db.Prepare("UPDATE embeddings SET identity_id = ?1 WHERE identity_id = ?2", move));
    rc = move.BindText(1, keep);
    if (rc == SQLITE_OK) rc = move.BindText(2, drop);
    PMF_RETURN_IF_ERROR(db.Run(move, rc, "cannot move face embeddings"));
    Statement identity;
    PMF_RETURN_IF_ERROR(db.Prepare("DELETE FROM identities WHERE id = ?", identity));
    return db.Run(identity, identity.BindText(1, drop), "cannot delete identity");
  });
}

core::Status SqliteGalleryStore::Wipe() {
  const Connection db(db_, path_);
  return db.Transaction([&]() -> core::Status {
    PMF_RETURN_IF_ERROR(db.Exec("DELETE FROM embeddings"));
    return db.Exec("DELETE FROM identities");
  });
}

core::StatusOr<bool> SqliteGalleryStore::WaitForChange(std::chrono::milliseconds timeout) {
  std::this_thread::sleep_for(timeout);
  return false;
}

core::Status SqliteGalleryStore::EraseDeletedTraces() {
  const Connection db(db_, path_);
  int wal_frames = 0;
  int checkpointed = 0;
  const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, &wal_frames,
                                           &checkpointed);
  if (rc != SQLITE_OK) return db.Error(rc, "cannot checkpoint and truncate the WAL");
  return absl::OkStatus();
}

}  // namespace pmf::face_gallery
