#include "pmf/face_gallery/postgres_gallery_store.h"

#include <poll.h>

#include <algorithm>
#include <thread>
#include <unordered_map>

#include "absl/strings/str_cat.h"

#include "pmf/face_gallery/gallery_store_factory.h"
#include "pmf/postgres/session.h"

// What "no trace" means on PostgreSQL (the facts for docs/fleet.md):
// - Live tables: Delete removes the rows; EraseDeletedTraces runs VACUUM
//   FULL, which writes each table, its TOAST table and its indexes to new
//   files and truncates the old ones at commit (unlinked at the next
//   checkpoint), so no file of the cluster holds the deleted bytes. Plain
//   VACUUM only marks the space free: an emptied page keeps its old bytes
//   until a later insert happens to overwrite them (PageRepairFragmentation
//   resets pd_upper without zeroing), which postgres_forget_test measures.
//   VACUUM FULL holds an ACCESS EXCLUSIVE lock on each table while it
//   rewrites it: the fleet's writes wait that long (~table size / disk speed).
// - WAL: every insert is also in pg_wal (the row, or a full-page image).
//   A segment is recycled after the checkpoint that no longer needs it
//   (max_wal_size, min_wal_size, wal_keep_size, replication slots decide
//   when) and keeps the old bytes until new WAL overwrites it: a forgotten
//   face stays readable in pg_wal until then. Nothing in SQL erases it.
// - Archives and replicas: archive_command copies and base backups keep the
//   bytes for their own retention; a streaming replica replays the DELETE and
//   the VACUUM FULL (its tables are clean too) but has its own pg_wal.

namespace pmf::face_gallery {
namespace {

using pg::Param;
using pg::Result;

// [ms] Between connection attempts while the database is down: a write in
// between fails at once (Gallery's lock is not held for a connect), and a
// server notices a database that is back within this.
constexpr std::chrono::milliseconds kReconnectInterval{500};
// [ms] A statement that runs longer fails Unavailable rather than holding
// Gallery's lock (a stuck lock, a database that stopped answering). A write
// is a few ms; Load fetches in batches, each well under this.
constexpr int kStatementTimeoutMs = 10'000;
// Embedding rows per FETCH of Load: ~5 MB of vectors a round trip.
constexpr int kLoadBatchRows = 10'000;
// pg_advisory_xact_lock key held while the schema is checked or created, so
// two servers starting on an empty database do not both create it ("PMFG").
constexpr std::int64_t kSchemaLockKey = 0x504d4647;

// embeddings is hash-partitioned by identity into 64 tables so that
// EraseDeletedTraces rewrites (VACUUM FULL, an exclusive lock) only the
// partitions a Delete or Merge touched: a 64th of the fleet's vectors and
// thumbnails. Measured on 100,000 x 5 embeddings without thumbnails: 5-13 s
// for the whole table on a loaded 2-core machine, which every server's
// writes would wait for at each Forget (postgres_store_disk_test.cc).
constexpr const char* kCreateSchema = R"sql(
CREATE TABLE gallery_meta(
  singleton BOOLEAN PRIMARY KEY DEFAULT TRUE CHECK (singleton),
  application TEXT NOT NULL,
  schema_version BIGINT NOT NULL,
  last_seq BIGINT NOT NULL DEFAULT 0,
  pruned_through BIGINT NOT NULL DEFAULT 0,
  auto_learn BOOLEAN);
CREATE TABLE identities(
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL DEFAULT '',
  first_seen_ms BIGINT NOT NULL,
  last_seen_ms BIGINT NOT NULL,
  auto_learned BOOLEAN NOT NULL,
  pos BIGINT GENERATED ALWAYS AS IDENTITY UNIQUE);
CREATE TABLE embeddings(
  id BIGINT GENERATED ALWAYS AS IDENTITY,
  identity_id TEXT NOT NULL REFERENCES identities(id) ON DELETE CASCADE,
  vector BYTEA NOT NULL CHECK (length(vector) = 512),
  thumbnail BYTEA NOT NULL DEFAULT '',
  seen_ms BIGINT NOT NULL,
  PRIMARY KEY (identity_id, id)) PARTITION BY HASH (identity_id);
DO $$ BEGIN
  FOR i IN 0..63 LOOP
    EXECUTE format('CREATE TABLE embeddings_%s PARTITION OF embeddings '
                   'FOR VALUES WITH (MODULUS 64, REMAINDER %s)', i, i);
  END LOOP;
END $$;
-- The vector inline and uncompressed (512 bytes of floats do not compress);
-- thumbnails (JPEG, already compressed) out of line without a pglz attempt.
ALTER TABLE embeddings ALTER COLUMN vector SET STORAGE PLAIN,
                       ALTER COLUMN thumbnail SET STORAGE EXTERNAL;
CREATE TABLE gallery_changes(
  seq BIGINT PRIMARY KEY,
  kind TEXT NOT NULL
    CHECK (kind IN ('identity', 'embedding', 'forget', 'merge', 'auto_learn', 'wipe')),
  identity_id TEXT NOT NULL DEFAULT '',
  embedding_id BIGINT,
  merged_into TEXT NOT NULL DEFAULT '',
  auto_learn BOOLEAN NOT NULL DEFAULT FALSE);
CREATE INDEX gallery_changes_by_identity ON gallery_changes(identity_id);
CREATE INDEX gallery_changes_by_merged_into ON gallery_changes(merged_into)
  WHERE kind = 'merge';
)sql";

// The tables of a gallery: one of them without gallery_meta is another
// program's.
constexpr const char* kGalleryTables[] = {"identities", "embeddings", "gallery_changes"};

const char* KindName(GalleryChange::Kind kind) {
  switch (kind) {
    case GalleryChange::Kind::kIdentity:
      return "identity";
    case GalleryChange::Kind::kEmbedding:
      return "embedding";
    case GalleryChange::Kind::kForget:
      return "forget";
    case GalleryChange::Kind::kMerge:
      return "merge";
    case GalleryChange::Kind::kAutoLearn:
      return "auto_learn";
    case GalleryChange::Kind::kWipe:
      return "wipe";
  }
  return "?";
}

std::optional<GalleryChange::Kind> KindFromName(std::string_view name) {
  for (auto kind : {GalleryChange::Kind::kIdentity, GalleryChange::Kind::kEmbedding,
                    GalleryChange::Kind::kForget, GalleryChange::Kind::kMerge,
                    GalleryChange::Kind::kAutoLearn, GalleryChange::Kind::kWipe}) {
    if (name == KindName(kind)) return kind;
  }
  return std::nullopt;
}

// One change row of a write transaction.
struct ChangeRow {
  GalleryChange::Kind kind;
  std::string_view identity_id;
  std::optional<std::int64_t> embedding_id{};
  std::string_view merged_into{};
  bool auto_learn = false;
};

core::Status AddChange(pg::Session& session, std::int64_t seq, const ChangeRow& row) {
  return session
      .Query(
          "INSERT INTO gallery_changes(seq, kind, identity_id, embedding_id, merged_into, "
          "auto_learn) VALUES ($1, $2, $3, $4, $5, $6)",
          {Param::Int(seq), Param::Text(KindName(row.kind)), Param::Text(row.identity_id),
           row.embedding_id ? Param::Int(*row.embedding_id) : Param::Null(),
           Param::Text(row.merged_into), Param::Bool(row.auto_learn)})
      .status();
}

// Inserts one embedding row; its id.
core::StatusOr<std::int64_t> InsertEmbedding(pg::Session& session, std::string_view identity_id,
                                             const Embedding& embedding,
                                             std::string_view thumbnail_jpeg,
                                             std::int64_t seen_ms) {
  PMF_ASSIGN_OR_RETURN(
      const Result inserted,
      session.Query("INSERT INTO embeddings(identity_id, vector, thumbnail, seen_ms) "
                    "VALUES ($1, $2, $3, $4) RETURNING id",
                    {Param::Text(identity_id), Param::Bytes(EncodeEmbedding(embedding)),
                     Param::Bytes(thumbnail_jpeg), Param::Int(seen_ms)}));
  return inserted.Int64(0, 0);
}

core::Status NotFound(const pg::Session& session, std::string_view id) {
  return absl::NotFoundError(absl::StrCat("face gallery database ", session.describe(),
                                          ": no face identity with id \"", std::string(id), "\""));
}

// The gallery_meta row says this is a pmf gallery of a schema this build reads.
core::Status CheckMeta(pg::Session& session) {
  auto meta = session.Query("SELECT application, schema_version FROM gallery_meta");
  if (!meta.ok() && meta.status().code() == absl::StatusCode::kUnavailable) return meta.status();
  if (!meta.ok() || meta->rows() != 1 || meta->Bytes(0, 0) != kPostgresApplication) {
    return absl::FailedPreconditionError(
        absl::StrCat("database ", session.describe(),
                     " is not a pmf face gallery (its gallery_meta table is another program's)"));
  }
  const std::int64_t version = meta->Int64(0, 1);
  if (version != kPostgresSchemaVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("face gallery database ", session.describe(), " has schema version ", version,
                     ", this build reads version ", kPostgresSchemaVersion));
  }
  return absl::OkStatus();
}

// Under the schema lock: creates the tables in an empty database, refuses one
// whose gallery tables are another program's, checks an existing gallery.
core::Status CheckOrCreateSchemaLocked(pg::Session& session) {
  PMF_RETURN_IF_ERROR(
      session.Query("SELECT pg_advisory_xact_lock($1)", {Param::Int(kSchemaLockKey)}).status());
  PMF_ASSIGN_OR_RETURN(const Result meta,
                       session.Query("SELECT to_regclass('gallery_meta') IS NOT NULL"));
  if (meta.Bool(0, 0)) return CheckMeta(session);
  for (const char* table : kGalleryTables) {
    PMF_ASSIGN_OR_RETURN(const Result exists,
                         session.Query("SELECT to_regclass($1) IS NOT NULL", {Param::Text(table)}));
    if (exists.Bool(0, 0)) {
      return absl::FailedPreconditionError(
          absl::StrCat("database ", session.describe(), " holds another program's table \"", table,
                       "\" (no gallery_meta): not a pmf face gallery"));
    }
  }
  PMF_RETURN_IF_ERROR(session.Exec(kCreateSchema));
  return session
      .Query("INSERT INTO gallery_meta(application, schema_version) VALUES ($1, $2)",
             {Param::Text(kPostgresApplication), Param::Int(kPostgresSchemaVersion)})
      .status();
}

// `begin` (a BEGIN statement), `body`, COMMIT; ROLLBACK when any of them
// fails. The status of the first that failed.
template <typename Body>
core::Status InTransaction(pg::Session& session, const char* begin, Body body) {
  core::Status status = session.Exec(begin);
  if (status.ok()) status = body();
  if (status.ok()) status = session.Exec("COMMIT");
  if (!status.ok()) session.Rollback();
  return status;
}

// A read of one consistent moment of the database (Load, ChangesSince).
constexpr const char* kBeginSnapshot = "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY";

core::Status CheckOrCreateSchema(pg::Session& session) {
  return InTransaction(session, "BEGIN", [&] { return CheckOrCreateSchemaLocked(session); });
}

// The embeddings partitions holding rows of `id`.
core::StatusOr<std::vector<std::string>> PartitionsOf(pg::Session& session, std::string_view id) {
  PMF_ASSIGN_OR_RETURN(const Result rows,
                       session.Query("SELECT DISTINCT tableoid::regclass::text FROM embeddings "
                                     "WHERE identity_id = $1",
                                     {Param::Text(id)}));
  std::vector<std::string> partitions;
  for (int row = 0; row < rows.rows(); ++row) partitions.emplace_back(rows.Bytes(row, 0));
  return partitions;
}

// Puts rows in ascending `ids` order (the partitions come back one after the
// other), following the permutation's cycles in place: no second copy of a
// vector that holds the whole gallery.
void SortByRowId(std::vector<StoredEmbedding>& rows, const std::vector<std::int64_t>& ids) {
  if (std::is_sorted(ids.begin(), ids.end())) return;
  std::vector<std::size_t> source(rows.size());  // source[k]: the row that belongs at k
  for (std::size_t k = 0; k < source.size(); ++k) source[k] = k;
  std::sort(source.begin(), source.end(),
            [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  for (std::size_t start = 0; start < rows.size(); ++start) {
    if (source[start] == start) continue;
    StoredEmbedding held = std::move(rows[start]);
    std::size_t k = start;
    while (source[k] != start) {
      rows[k] = std::move(rows[source[k]]);
      const std::size_t next = source[k];
      source[k] = k;
      k = next;
    }
    rows[k] = std::move(held);
    source[k] = k;
  }
}

Identity IdentityFrom(const Result& rows, int row, int first_column) {
  Identity identity;
  identity.id = rows.Bytes(row, first_column);
  identity.name = rows.Bytes(row, first_column + 1);
  identity.first_seen_ms = rows.Int64(row, first_column + 2);
  identity.last_seen_ms = rows.Int64(row, first_column + 3);
  identity.auto_learned = rows.Bool(row, first_column + 4);
  return identity;
}

core::Status LoadIdentities(pg::Session& session, GallerySnapshot& snapshot) {
  PMF_ASSIGN_OR_RETURN(const Result identities,
                       session.Query("SELECT id, name, first_seen_ms, last_seen_ms, "
                                     "auto_learned FROM identities ORDER BY pos"));
  snapshot.identities.reserve(identities.rows());
  for (int row = 0; row < identities.rows(); ++row) {
    snapshot.identities.push_back(IdentityFrom(identities, row, 0));
  }
  return absl::OkStatus();
}

// After LoadIdentities: every embedding, counted into its identity, in
// insertion order. A scan without ORDER BY (1.4 s instead of 2.5 s for
// 500,000 rows through an index) and SortByRowId.
core::Status LoadEmbeddings(pg::Session& session, GallerySnapshot& snapshot) {
  std::unordered_map<std::string_view, std::size_t> index;
  for (std::size_t i = 0; i < snapshot.identities.size(); ++i) {
    index.emplace(snapshot.identities[i].id, i);
  }
  // The planner's row estimate: one allocation instead of ~20 doublings of a
  // vector that reaches ~270 MB for a fleet's gallery.
  PMF_ASSIGN_OR_RETURN(const Result estimate,
                       session.Query("SELECT coalesce(sum(greatest(c.reltuples, 0)), 0)::bigint "
                                     "FROM pg_class c JOIN pg_inherits i ON i.inhrelid = c.oid "
                                     "WHERE i.inhparent = 'embeddings'::regclass"));
  snapshot.embeddings.reserve(static_cast<std::size_t>(estimate.Int64(0, 0)));
  std::vector<std::int64_t> row_ids;
  row_ids.reserve(snapshot.embeddings.capacity());
  PMF_RETURN_IF_ERROR(session.Exec(
      "DECLARE pmf_load NO SCROLL CURSOR FOR SELECT id, identity_id, vector FROM embeddings"));
  for (;;) {
    PMF_ASSIGN_OR_RETURN(
        const Result batch,
        session.Query(absl::StrCat("FETCH FORWARD ", kLoadBatchRows, " FROM pmf_load")));
    for (int row = 0; row < batch.rows(); ++row) {
      const auto owner = index.find(batch.Bytes(row, 1));
      auto vector = DecodeEmbedding(batch.Bytes(row, 2));
      if (owner == index.end() || !vector.ok()) {
        return absl::DataLossError(absl::StrCat(
            "face gallery database ", session.describe(), ": embedding row ", batch.Int64(row, 0),
            ": ", vector.ok() ? "its identity is missing" : vector.status().message()));
      }
      ++snapshot.identities[owner->second].embeddings;
      row_ids.push_back(batch.Int64(row, 0));
      StoredEmbedding& stored = snapshot.embeddings.emplace_back();
      stored.identity_id = owner->first;
      stored.vector = *vector;
    }
    if (batch.rows() < kLoadBatchRows) break;
  }
  SortByRowId(snapshot.embeddings, row_ids);
  return absl::OkStatus();
}

}  // namespace

core::StatusOr<std::unique_ptr<PostgresGalleryStore>> PostgresGalleryStore::Open(
    std::string url, PostgresStoreOptions options) {
  PMF_ASSIGN_OR_RETURN(ConnInfo conninfo, pg::ParseConnInfo(url, "face gallery store url"));
  auto store = std::unique_ptr<PostgresGalleryStore>(
      new PostgresGalleryStore(std::move(conninfo), RedactStoreUrl(url), options));
  const auto session = store->Session();
  if (!session.ok() && session.status().code() != absl::StatusCode::kUnavailable) {
    return session.status();
  }
  return store;
}

PostgresGalleryStore::PostgresGalleryStore(ConnInfo conninfo, std::string describe,
                                           PostgresStoreOptions options)
    : conninfo_(std::move(conninfo)), describe_(std::move(describe)), options_(options) {}

PostgresGalleryStore::~PostgresGalleryStore() = default;

core::StatusOr<std::unique_ptr<pg::Session>> PostgresGalleryStore::Connect() const {
  PMF_ASSIGN_OR_RETURN(auto session, pg::Session::Connect(conninfo_, describe_));
  PMF_RETURN_IF_ERROR(session->Exec(absl::StrCat("SET statement_timeout = ", kStatementTimeoutMs)));
  return session;
}

core::StatusOr<pg::Session*> PostgresGalleryStore::Session() {
  if (session_ != nullptr && session_->connected()) return session_.get();
  session_.reset();
  const Clock::time_point now = Clock::now();
  if (now < next_connect_) return connect_error_;
  next_connect_ = now + kReconnectInterval;
  auto connected = Connect();
  core::Status status = connected.status();
  if (status.ok()) status = CheckOrCreateSchema(**connected);
  SetHealth(status.code() == absl::StatusCode::kUnavailable ? status : absl::OkStatus());
  if (!status.ok()) {
    connect_error_ = status;
    return status;
  }
  session_ = std::move(*connected);
  return session_.get();
}

core::Status PostgresGalleryStore::Note(core::Status status) {
  if (session_ != nullptr && !session_->connected()) {
    session_.reset();
    // The next call tries at once: the connection broke, the database may
    // well be there (a restart); from then on kReconnectInterval applies.
    next_connect_ = Clock::now();
    connect_error_ = status;
  }
  SetHealth(status.code() == absl::StatusCode::kUnavailable ? status : absl::OkStatus());
  return status;
}

void PostgresGalleryStore::SetHealth(const core::Status& status) {
  std::lock_guard<std::mutex> lock(health_mutex_);
  health_ = status;
}

core::Status PostgresGalleryStore::Health() const {
  std::lock_guard<std::mutex> lock(health_mutex_);
  return health_;
}

template <typename Body>
core::Status PostgresGalleryStore::WriteTransaction(int changes, Body body) {
  PMF_ASSIGN_OR_RETURN(pg::Session * session, Session());
  std::int64_t last_seq = 0;
  const core::Status status = InTransaction(*session, "BEGIN", [&]() -> core::Status {
    // The serialization point of the fleet's writers (see the header).
    PMF_ASSIGN_OR_RETURN(
        const Result counter,
        session->Query(
            "UPDATE gallery_meta SET last_seq = last_seq + $1, "
            "pruned_through = GREATEST(pruned_through, last_seq + $1 - $2) RETURNING last_seq",
            {Param::Int(changes), Param::Int(options_.change_log_rows)}));
    last_seq = counter.Int64(0, 0);
    PMF_RETURN_IF_ERROR(body(*session, last_seq - changes + 1));
    PMF_RETURN_IF_ERROR(Prune(*session, last_seq, changes));
    return session
        ->Query("SELECT pg_notify($1, $2)",
                {Param::Text(kNotifyChannel), Param::Text(std::to_string(last_seq))})
        .status();
  });
  if (status.ok()) {
    for (std::int64_t seq = last_seq - changes + 1; seq <= last_seq; ++seq) own_seqs_.insert(seq);
  }
  return Note(status);
}

core::Status PostgresGalleryStore::Prune(pg::Session& session, std::int64_t last_seq, int changes) {
  // gallery_meta.pruned_through moved with the counter; the rows go in steps
  // of a hundredth of the log, so most writes skip this statement.
  const std::int64_t stride = std::max<std::int64_t>(1, options_.change_log_rows / 100);
  if (last_seq / stride == (last_seq - changes) / stride) return absl::OkStatus();
  return session
      .Query("DELETE FROM gallery_changes WHERE seq <= $1",
             {Param::Int(last_seq - options_.change_log_rows)})
      .status();
}

core::StatusOr<GallerySnapshot> PostgresGalleryStore::Load() {
  PMF_ASSIGN_OR_RETURN(pg::Session * session, Session());
  GallerySnapshot snapshot;
  PMF_RETURN_IF_ERROR(Note(InTransaction(*session, kBeginSnapshot, [&]() -> core::Status {
    PMF_ASSIGN_OR_RETURN(const Result meta,
                         session->Query("SELECT last_seq, auto_learn FROM gallery_meta"));
    snapshot.change_seq = meta.Int64(0, 0);
    if (!meta.IsNull(0, 1)) snapshot.auto_learn = meta.Bool(0, 1);
    PMF_RETURN_IF_ERROR(LoadIdentities(*session, snapshot));
    return LoadEmbeddings(*session, snapshot);
  })));
  // Commits up to the snapshot are in it: ChangesSince starts after them.
  own_seqs_.erase(own_seqs_.begin(), own_seqs_.upper_bound(snapshot.change_seq));
  return snapshot;
}

core::Status PostgresGalleryStore::Insert(const Identity& identity, const Embedding* embedding,
                                          std::string_view thumbnail_jpeg, std::int64_t seen_ms) {
  const int changes = embedding == nullptr ? 1 : 2;
  return WriteTransaction(changes, [&](pg::Session& session, std::int64_t seq) -> core::Status {
    PMF_RETURN_IF_ERROR(
        session
            .Query("INSERT INTO identities(id, name, first_seen_ms, last_seen_ms, auto_learned) "
                   "VALUES ($1, $2, $3, $4, $5)",
                   {Param::Text(identity.id), Param::Text(identity.name),
                    Param::Int(identity.first_seen_ms), Param::Int(identity.last_seen_ms),
                    Param::Bool(identity.auto_learned)})
            .status());
    PMF_RETURN_IF_ERROR(AddChange(session, seq, {GalleryChange::Kind::kIdentity, identity.id}));
    if (embedding == nullptr) return absl::OkStatus();
    PMF_ASSIGN_OR_RETURN(
        const std::int64_t embedding_id,
        InsertEmbedding(session, identity.id, *embedding, thumbnail_jpeg, seen_ms));
    return AddChange(session, seq + 1,
                     {GalleryChange::Kind::kEmbedding, identity.id, embedding_id});
  });
}

core::Status PostgresGalleryStore::Update(const Identity& identity, const Embedding* embedding,
                                          std::string_view thumbnail_jpeg, std::int64_t seen_ms) {
  const int changes = embedding == nullptr ? 1 : 2;
  return WriteTransaction(changes, [&](pg::Session& session, std::int64_t seq) -> core::Status {
    PMF_ASSIGN_OR_RETURN(
        const Result updated,
        session.Query("UPDATE identities SET name = $1, last_seen_ms = $2 WHERE id = $3",
                      {Param::Text(identity.name), Param::Int(identity.last_seen_ms),
                       Param::Text(identity.id)}));
    if (updated.Affected() == 0) return NotFound(session, identity.id);
    PMF_RETURN_IF_ERROR(AddChange(session, seq, {GalleryChange::Kind::kIdentity, identity.id}));
    if (embedding == nullptr) return absl::OkStatus();
    PMF_ASSIGN_OR_RETURN(
        const std::int64_t embedding_id,
        InsertEmbedding(session, identity.id, *embedding, thumbnail_jpeg, seen_ms));
    return AddChange(session, seq + 1,
                     {GalleryChange::Kind::kEmbedding, identity.id, embedding_id});
  });
}

core::StatusOr<StoredThumbnail> PostgresGalleryStore::NewestThumbnail(std::string_view id) {
  PMF_ASSIGN_OR_RETURN(pg::Session * session, Session());
  const core::StatusOr<Result> found = session->Query(
      "SELECT thumbnail, seen_ms FROM embeddings WHERE identity_id = $1"
      " AND length(thumbnail) > 0 ORDER BY seen_ms DESC, id DESC LIMIT 1",
      {Param::Text(id)});
  PMF_RETURN_IF_ERROR(Note(found.status()));
  if (found->rows() == 0) {
    return absl::NotFoundError(absl::StrCat("face gallery database ", session->describe(),
                                            ": face identity \"", std::string(id),
                                            "\" has no stored face crop"));
  }
  return StoredThumbnail{std::string(found->Bytes(0, 0)), found->Int64(0, 1)};
}

core::Status PostgresGalleryStore::Delete(std::string_view id) {
  std::vector<std::string> touched;
  const core::Status status =
      WriteTransaction(1, [&](pg::Session& session, std::int64_t seq) -> core::Status {
        PMF_ASSIGN_OR_RETURN(touched, PartitionsOf(session, id));
        // The cascade deletes its embeddings (and their TOASTed thumbnails).
        PMF_ASSIGN_OR_RETURN(
            const Result deleted,
            session.Query("DELETE FROM identities WHERE id = $1", {Param::Text(id)}));
        if (deleted.Affected() == 0) return NotFound(session, id);
        // The log keeps nothing but the kForget row: a reader that never saw the
        // identity needs none of its changes, one that did applies the forget.
        PMF_RETURN_IF_ERROR(
            session.Query("DELETE FROM gallery_changes WHERE identity_id = $1", {Param::Text(id)})
                .status());
        // "B merged into id" is, once id is forgotten, "B is forgotten" too.
        PMF_RETURN_IF_ERROR(
            session
                .Query("UPDATE gallery_changes SET kind = 'forget', merged_into = '' "
                       "WHERE kind = 'merge' AND merged_into = $1",
                       {Param::Text(id)})
                .status());
        return AddChange(session, seq, {GalleryChange::Kind::kForget, id});
      });
  if (status.ok()) dirty_partitions_.insert(touched.begin(), touched.end());
  return status;
}

core::Status PostgresGalleryStore::Merge(std::string_view keep, std::string_view drop) {
  if (keep == drop) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot merge face identity \"", std::string(keep), "\" into itself"));
  }
  std::vector<std::string> touched;
  const core::Status status =
      WriteTransaction(2, [&](pg::Session& session, std::int64_t seq) -> core::Status {
        PMF_ASSIGN_OR_RETURN(touched, PartitionsOf(session, drop));
        PMF_ASSIGN_OR_RETURN(
            const Result kept,
            session.Query(
                "UPDATE identities k SET first_seen_ms = LEAST(k.first_seen_ms, "
                "d.first_seen_ms), last_seen_ms = GREATEST(k.last_seen_ms, d.last_seen_ms) "
                "FROM identities d WHERE k.id = $1 AND d.id = $2",
                {Param::Text(keep), Param::Text(drop)}));
        if (kept.Affected() == 0) {
          return absl::NotFoundError(absl::StrCat(
              "face gallery database ", session.describe(), ": cannot merge \"", std::string(drop),
              "\" into \"", std::string(keep), "\": one of them is gone"));
        }
        for (const char* move : {"UPDATE embeddings SET identity_id = $1 WHERE identity_id = $2",
                                 // Older kEmbedding changes name the owner now, so a
                                 // reader that never saw `drop` still gives `keep` them.
                                 "UPDATE gallery_changes SET identity_id = $1 "
                                 "WHERE kind = 'embedding' AND identity_id = $2"}) {
          PMF_RETURN_IF_ERROR(session.Query(move, {Param::Text(keep), Param::Text(drop)}).status());
        }
        PMF_RETURN_IF_ERROR(
            session.Query("DELETE FROM identities WHERE id = $1", {Param::Text(drop)}).status());
        PMF_RETURN_IF_ERROR(
            AddChange(session, seq, {GalleryChange::Kind::kMerge, drop, std::nullopt, keep}));
        return AddChange(session, seq + 1, {GalleryChange::Kind::kIdentity, keep});
      });
  // The moved rows' old versions stay in drop's partitions until rewritten.
  if (status.ok()) dirty_partitions_.insert(touched.begin(), touched.end());
  return status;
}

core::Status PostgresGalleryStore::Wipe() {
  return WriteTransaction(1, [&](pg::Session& session, std::int64_t seq) -> core::Status {
    PMF_RETURN_IF_ERROR(session.Exec("TRUNCATE embeddings, identities, gallery_changes"));
    return AddChange(session, seq, {GalleryChange::Kind::kWipe, ""});
  });
}

core::Status PostgresGalleryStore::SetAutoLearn(bool on) {
  return WriteTransaction(1, [&](pg::Session& session, std::int64_t seq) -> core::Status {
    PMF_RETURN_IF_ERROR(
        session.Query("UPDATE gallery_meta SET auto_learn = $1", {Param::Bool(on)}).status());
    return AddChange(session, seq, {GalleryChange::Kind::kAutoLearn, "", std::nullopt, "", on});
  });
}

core::Status PostgresGalleryStore::EraseDeletedTraces() {
  PMF_ASSIGN_OR_RETURN(pg::Session * session, Session());
  // VACUUM runs outside a transaction and may take longer than a statement.
  core::Status status = session->Exec("SET statement_timeout = 0");
  // identities holds names (and older versions of renamed ones); the
  // partitions the deletes touched hold vectors and thumbnails. The change
  // log holds ids only.
  std::string tables = "identities";
  for (const std::string& partition : dirty_partitions_) absl::StrAppend(&tables, ", ", partition);
  if (status.ok()) status = session->Exec("VACUUM FULL " + tables);
  if (status.ok()) dirty_partitions_.clear();
  const core::Status reset =
      session->Exec(absl::StrCat("SET statement_timeout = ", kStatementTimeoutMs));
  return Note(status.ok() ? reset : status);
}

core::StatusOr<ChangeBatch> PostgresGalleryStore::ChangesSince(std::int64_t seq) {
  PMF_ASSIGN_OR_RETURN(pg::Session * session, Session());
  ChangeBatch batch;
  batch.last_seq = seq;
  const auto read = [&]() -> core::Status {
    PMF_ASSIGN_OR_RETURN(const Result meta,
                         session->Query("SELECT last_seq, pruned_through FROM gallery_meta"));
    const std::int64_t last_seq = meta.Int64(0, 0);
    if (seq < meta.Int64(0, 1) || seq > last_seq) {
      batch.reload_needed = true;
      return absl::OkStatus();
    }
    if (seq == last_seq) return absl::OkStatus();
    PMF_ASSIGN_OR_RETURN(
        const Result rows,
        session->Query(
            "SELECT c.seq, c.kind, c.identity_id, c.merged_into, c.auto_learn, "
            "i.id, i.name, i.first_seen_ms, i.last_seen_ms, i.auto_learned, e.vector "
            "FROM gallery_changes c "
            "LEFT JOIN identities i ON c.kind = 'identity' AND i.id = c.identity_id "
            "LEFT JOIN embeddings e ON c.kind = 'embedding' AND e.identity_id = c.identity_id "
            "AND e.id = c.embedding_id "
            "WHERE c.seq > $1 ORDER BY c.seq LIMIT $2",
            {Param::Int(seq), Param::Int(options_.change_batch)}));
    for (int row = 0; row < rows.rows(); ++row) {
      batch.last_seq = rows.Int64(row, 0);
      if (own_seqs_.count(batch.last_seq) != 0) continue;
      GalleryChange& change = batch.changes.emplace_back();
      change.seq = batch.last_seq;
      const auto kind = KindFromName(rows.Bytes(row, 1));
      if (!kind) {
        return absl::DataLossError(absl::StrCat("face gallery database ", describe_, ": change ",
                                                change.seq, " has unknown kind \"",
                                                std::string(rows.Bytes(row, 1)), "\""));
      }
      change.kind = *kind;
      change.identity_id = rows.Bytes(row, 2);
      change.merged_into = rows.Bytes(row, 3);
      change.auto_learn = rows.Bool(row, 4);
      if (!rows.IsNull(row, 5)) change.identity = IdentityFrom(rows, row, 5);
      if (!rows.IsNull(row, 10)) {
        auto vector = DecodeEmbedding(rows.Bytes(row, 10));
        if (!vector.ok()) {
          return absl::DataLossError(absl::StrCat("face gallery database ", describe_, ": change ",
                                                  change.seq, ": ", vector.status().message()));
        }
        change.embedding = *vector;
      }
    }
    // A short batch saw everything up to the counter; after a full one the
    // next call goes on from the last row.
    if (rows.rows() < options_.change_batch) batch.last_seq = last_seq;
    return absl::OkStatus();
  };
  PMF_RETURN_IF_ERROR(Note(InTransaction(*session, kBeginSnapshot, read)));
  own_seqs_.erase(own_seqs_.begin(), own_seqs_.upper_bound(batch.last_seq));
  return batch;
}

core::Status PostgresGalleryStore::ListenerReady() {
  const Clock::time_point now = Clock::now();
  if (now < next_listen_connect_) {
    return absl::UnavailableError(
        absl::StrCat("face gallery database ", describe_, " cannot be reached (retrying)"));
  }
  next_listen_connect_ = now + kReconnectInterval;
  auto connected = pg::Session::Connect(conninfo_, describe_);
  core::Status status = connected.status();
  if (status.ok())
    status = (*connected)->Exec(absl::StrCat("LISTEN ", std::string(kNotifyChannel)));
  SetHealth(status.code() == absl::StatusCode::kUnavailable ? status : absl::OkStatus());
  if (status.ok()) listener_ = std::move(*connected);
  return status;
}

bool PostgresGalleryStore::DrainNotifications() {
  bool any = false;
  while (PGnotify* notify = PQnotifies(listener_->conn())) {
    any = true;
    PQfreemem(notify);
  }
  return any;
}

core::StatusOr<bool> PostgresGalleryStore::WaitForChange(std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  for (;;) {
    if (listener_ == nullptr || !listener_->connected()) {
      listener_.reset();
      const core::Status status = ListenerReady();
      // Changes committed while nobody listened raised no notification here.
      if (status.ok()) return true;
      if (Clock::now() >= deadline) return status;
      std::this_thread::sleep_until(std::min(next_listen_connect_, deadline));
      continue;
    }
    if (DrainNotifications()) return true;
    const auto remaining =
        std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (remaining <= 0) return false;
    pollfd socket{PQsocket(listener_->conn()), POLLIN, 0};
    const int ready = ::poll(&socket, 1, static_cast<int>(remaining));
    if (ready == 0) return false;
    if (ready > 0 && PQconsumeInput(listener_->conn()) == 0) {
      SetHealth(absl::UnavailableError(
          absl::StrCat("face gallery database ", describe_,
                       ": lost the listening connection: ", PQerrorMessage(listener_->conn()))));
      listener_.reset();
    }
  }
}

}  // namespace pmf::face_gallery
