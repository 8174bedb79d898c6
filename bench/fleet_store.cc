#include "fleet_store.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "bench_stats.h"
#include "dlib_shaped.h"
#include "pmf/face_gallery/gallery.h"
#if PMF_BENCH_FLEET_POSTGRES
#include <libpq-fe.h>

#include "pmf/face_gallery/postgres_gallery_store.h"
#include "postgres_server.h"
#endif

namespace pmf::bench {
namespace {

using face_gallery::ChangeBatch;
using face_gallery::Embedding;
using face_gallery::Gallery;
using face_gallery::GalleryConfig;
using face_gallery::GallerySnapshot;
using face_gallery::Identity;

class InMemoryStore final : public face_gallery::GalleryStore {
 public:
  explicit InMemoryStore(GallerySnapshot snapshot) : snapshot_(std::move(snapshot)) {}
  std::string Describe() const override { return "pmf-bench memory store"; }
  core::StatusOr<GallerySnapshot> Load() override { return snapshot_; }
  core::Status Insert(const Identity&, const Embedding*, std::string_view, std::int64_t) override {
    return absl::OkStatus();
  }
  core::Status Update(const Identity&, const Embedding*, std::string_view, std::int64_t) override {
    return absl::OkStatus();
  }
  core::StatusOr<face_gallery::StoredThumbnail> NewestThumbnail(std::string_view) override {
    return absl::NotFoundError("pmf-bench memory store keeps no face crops");
  }
  core::Status Delete(std::string_view) override { return absl::OkStatus(); }
  core::Status Merge(std::string_view, std::string_view) override { return absl::OkStatus(); }
  core::Status Wipe() override { return absl::OkStatus(); }
  core::Status EraseDeletedTraces() override { return absl::OkStatus(); }
  core::Status SetAutoLearn(bool) override { return absl::OkStatus(); }
  core::StatusOr<ChangeBatch> ChangesSince(std::int64_t seq) override {
    ChangeBatch batch;
    batch.last_seq = seq;
    return batch;
  }
  core::StatusOr<bool> WaitForChange(std::chrono::milliseconds timeout) override {
    std::this_thread::sleep_for(timeout);
    return false;
  }
  core::Status Health() const override { return absl::OkStatus(); }

 private:
  GallerySnapshot snapshot_;
};

#if PMF_BENCH_FLEET_POSTGRES
using face_gallery::PostgresGalleryStore;

// PostgreSQL's binary COPY format (docs: "COPY ... Binary Format"): a
// header, then per row a field count and each field as length + bytes, all
// integers in network byte order. One COPY of 500,000 rows instead of
// 500,000 commits.
class BinaryCopy {
 public:
  explicit BinaryCopy(PGconn* connection) : connection_(connection) {
    static constexpr char kSignature[] = "PGCOPY\n\377\r\n";
    buffer_.append(kSignature, sizeof kSignature);  // with its trailing '\0'
    AppendInt32(0);                                 // flags
    AppendInt32(0);                                 // header extension length
  }
  void StartRow(std::int16_t fields) { AppendBigEndian(static_cast<std::uint16_t>(fields), 2); }
  void Bytes(const void* data, std::size_t size) {
    AppendInt32(static_cast<std::int32_t>(size));
    buffer_.append(static_cast<const char*>(data), size);
  }
  void Text(std::string_view text) { Bytes(text.data(), text.size()); }
  void Int64(std::int64_t value) {
    AppendInt32(8);
    AppendBigEndian(static_cast<std::uint64_t>(value), 8);
  }
  void Bool(bool value) {
    AppendInt32(1);
    buffer_.push_back(value ? 1 : 0);
  }
  // Sends what is buffered when it is large; the last call sends the rest.
  core::Status Flush(bool last) {
    if (last) AppendBigEndian(0xffffu, 2);  // the trailer: field count -1
    if (!last && buffer_.size() < (std::size_t{1} << 20)) return absl::OkStatus();
    if (PQputCopyData(connection_, buffer_.data(), static_cast<int>(buffer_.size())) != 1) {
      return absl::UnavailableError(absl::StrCat("COPY: ", PQerrorMessage(connection_)));
    }
    buffer_.clear();
    return absl::OkStatus();
  }

 private:
  void AppendInt32(std::int32_t value) { AppendBigEndian(static_cast<std::uint32_t>(value), 4); }
  void AppendBigEndian(std::uint64_t value, int bytes) {
    for (int b = bytes - 1; b >= 0; --b) buffer_.push_back(static_cast<char>(value >> (8 * b)));
  }

  PGconn* connection_;
  std::string buffer_;
};

core::Status Exec(PGconn* connection, const char* sql, ExecStatusType expected) {
  PGresult* result = PQexec(connection, sql);
  const bool ok = PQresultStatus(result) == expected;
  std::string message = ok ? "" : PQresultErrorMessage(result);
  PQclear(result);
  if (!ok) return absl::UnavailableError(absl::StrCat(sql, ": ", message));
  return absl::OkStatus();
}

// COPY `sql` FROM STDIN, rows written by `rows(copy)`.
template <typename Rows>
core::Status Copy(PGconn* connection, const char* sql, Rows&& rows) {
  PMF_RETURN_IF_ERROR(Exec(connection, sql, PGRES_COPY_IN));
  BinaryCopy copy(connection);
  PMF_RETURN_IF_ERROR(rows(copy));
  PMF_RETURN_IF_ERROR(copy.Flush(/*last=*/true));
  if (PQputCopyEnd(connection, nullptr) != 1) {
    return absl::UnavailableError(absl::StrCat("COPY end: ", PQerrorMessage(connection)));
  }
  PGresult* result = PQgetResult(connection);
  const bool ok = PQresultStatus(result) == PGRES_COMMAND_OK;
  std::string message = ok ? "" : PQresultErrorMessage(result);
  PQclear(result);
  while ((result = PQgetResult(connection)) != nullptr) PQclear(result);
  if (!ok) return absl::UnavailableError(absl::StrCat(sql, ": ", message));
  return absl::OkStatus();
}

// Writes the snapshot's identities and embeddings into the (empty) gallery
// tables PostgresGalleryStore made, in one transaction. Creation and
// insertion order are the order of the rows (pos and id are identities).
core::Status Fill(const std::string& url, const GallerySnapshot& snapshot) {
  PGconn* connection = PQconnectdb(url.c_str());
  if (PQstatus(connection) != CONNECTION_OK) {
    const std::string message = PQerrorMessage(connection);
    PQfinish(connection);
    return absl::UnavailableError(message);
  }
  core::Status done = Exec(connection, "BEGIN", PGRES_COMMAND_OK);
  if (done.ok()) {
    done = Copy(connection,
                "COPY identities(id, name, first_seen_ms, last_seen_ms, auto_learned) FROM STDIN "
                "(FORMAT binary)",
                [&](BinaryCopy& copy) -> core::Status {
                  for (const Identity& identity : snapshot.identities) {
                    copy.StartRow(5);
                    copy.Text(identity.id);
                    copy.Text(identity.name);
                    copy.Int64(identity.first_seen_ms);
                    copy.Int64(identity.last_seen_ms);
                    copy.Bool(identity.auto_learned);
                    PMF_RETURN_IF_ERROR(copy.Flush(false));
                  }
                  return absl::OkStatus();
                });
  }
  if (done.ok()) {
    done =
        Copy(connection, "COPY embeddings(identity_id, vector, seen_ms) FROM STDIN (FORMAT binary)",
             [&](BinaryCopy& copy) -> core::Status {
               for (const face_gallery::StoredEmbedding& stored : snapshot.embeddings) {
                 const std::string vector = face_gallery::EncodeEmbedding(stored.vector);
                 copy.StartRow(3);
                 copy.Text(stored.identity_id);
                 copy.Bytes(vector.data(), vector.size());
                 copy.Int64(1);
                 PMF_RETURN_IF_ERROR(copy.Flush(false));
               }
               return absl::OkStatus();
             });
  }
  if (done.ok()) done = Exec(connection, "COMMIT", PGRES_COMMAND_OK);
  // The planner's statistics for Load's queries, as autovacuum would make.
  if (done.ok()) done = Exec(connection, "ANALYZE identities, embeddings", PGRES_COMMAND_OK);
  PQfinish(connection);
  return done;
}

core::StatusOr<std::unique_ptr<Gallery>> OpenOverPostgres(const std::string& url,
                                                          const GalleryConfig& config) {
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<PostgresGalleryStore> store,
                       PostgresGalleryStore::Open(url));
  return Gallery::Open(config, std::move(store));
}

// New faces for c): people no stored view belongs to, `first` onwards.
std::vector<Embedding> NewFaces(std::uint32_t first, int count) {
  const face_gallery::testing::DlibShaped shape;
  std::vector<Embedding> faces;
  for (int i = 0; i < count; ++i) faces.push_back(shape.View(first + i, 0));
  return faces;
}

struct LearnRun {
  double seconds = 0;
  int learned = 0;
  int failed = 0;
  std::string error;
};

LearnRun LearnAll(Gallery& gallery, const std::vector<Embedding>& faces, std::uint32_t name_base) {
  LearnRun run;
  const auto start = Clock::now();
  for (std::size_t i = 0; i < faces.size(); ++i) {
    auto learned = gallery.Learn(faces[i], absl::StrCat("guest ", name_base + i), "",
                                 /*now_ms=*/1000 + static_cast<std::int64_t>(i));
    if (learned.ok()) {
      ++run.learned;
    } else {
      ++run.failed;
      run.error = learned.status().ToString();
    }
  }
  run.seconds = MillisecondsSince(start) / 1000.0;
  return run;
}

void PrintLearnRun(const char* who, const LearnRun& run) {
  std::printf("  %-62s %9.1f   (%d learned in %.2f s%s%s)\n", who, run.learned / run.seconds,
              run.learned, run.seconds, run.failed ? ", failed: " : "", run.error.c_str());
}

int Fail(const core::Status& status) {
  std::fprintf(stderr, "pmf-bench: %s\n", status.ToString().c_str());
  return 1;
}

// A gallery database for the rows: `url`, or a private server's.
struct Database {
  std::optional<store::testing::PostgresServer> server;
  std::string url;
};

core::StatusOr<Database> PrepareDatabase(const FleetGalleryOptions& options,
                                         const GallerySnapshot& snapshot, double* fill_ms) {
  Database db;
  db.url = options.postgres_url;
  if (db.url.empty()) {
    PMF_ASSIGN_OR_RETURN(store::testing::PostgresServer started,
                         store::testing::PostgresServer::Start());
    db.server.emplace(std::move(started));
    db.url = db.server->ConnectionString();
  }
  // Makes the schema; a gallery already holding faces is not the bench's.
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<PostgresGalleryStore> store,
                       PostgresGalleryStore::Open(db.url));
  PMF_ASSIGN_OR_RETURN(GallerySnapshot existing, store->Load());
  if (!existing.identities.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat(store->Describe(), " already holds a gallery of ", existing.identities.size(),
                     " identities; give an empty database"));
  }
  core::Status filled;
  *fill_ms = Time([&] { filled = Fill(db.url, snapshot); });
  PMF_RETURN_IF_ERROR(filled);
  return db;
}

GalleryConfig FleetConfig(const FleetGalleryOptions& options, const GallerySnapshot& snapshot) {
  GalleryConfig config;
  config.max_identities = static_cast<int>(snapshot.identities.size()) * 2;
  config.max_embeddings_per_identity = options.views;
  return config;
}

// b) Gallery::Open over PostgreSQL, three times, and the store's Load alone.
core::Status TimeStartUp(const std::string& url, const GalleryConfig& config) {
  std::vector<double> load_ms, open_ms;
  for (int run = 0; run < 3; ++run) {
    PMF_ASSIGN_OR_RETURN(std::unique_ptr<PostgresGalleryStore> store,
                         PostgresGalleryStore::Open(url));
    core::Status loaded;
    load_ms.push_back(Time([&] { loaded = store->Load().status(); }));
    PMF_RETURN_IF_ERROR(loaded);
    core::StatusOr<std::unique_ptr<Gallery>> gallery;
    open_ms.push_back(Time([&] { gallery = OpenOverPostgres(url, config); }));
    PMF_RETURN_IF_ERROR(gallery.status());
  }
  const Summary load = Summarise(load_ms), open = Summarise(open_ms);
  std::printf("  %-62s %9.1f %8.1f %8.1f\n", "PostgresGalleryStore::Load (one snapshot)",
              load.median, load.p10, load.p90);
  std::printf("  %-62s %9.1f %8.1f %8.1f\n", "Gallery::Open (connect, schema check, Load, matrix)",
              open.median, open.p10, open.p90);
  std::printf("ratio Gallery::Open from PostgreSQL / 5 s target (median): %.3f\n",
              open.median / 5000.0);
  return absl::OkStatus();
}

// c) LearnFace of new people (a nearest search, then one INSERT transaction
// through the change log's counter row): one server, then two at once.
core::Status TimeLearning(const std::string& url, const GalleryConfig& config, int learns,
                          std::uint32_t first_person) {
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<Gallery> first, OpenOverPostgres(url, config));
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<Gallery> second, OpenOverPostgres(url, config));
  std::printf("learn throughput, LearnFace of %d new faces per server%-18s learns_per_s\n", learns,
              "");
  const LearnRun alone = LearnAll(*first, NewFaces(first_person, learns), 0);
  PrintLearnRun("1 server alone", alone);
  const auto faces_a = NewFaces(first_person + 1'000'000u, learns);
  const auto faces_b = NewFaces(first_person + 2'000'000u, learns);
  LearnRun runs[2];
  const auto start = Clock::now();
  std::thread other([&] { runs[1] = LearnAll(*second, faces_b, 2'000'000u); });
  runs[0] = LearnAll(*first, faces_a, 1'000'000u);
  other.join();
  const double both_seconds = MillisecondsSince(start) / 1000.0;
  PrintLearnRun("2 servers at once: server A", runs[0]);
  PrintLearnRun("2 servers at once: server B", runs[1]);
  const double combined = (runs[0].learned + runs[1].learned) / both_seconds;
  std::printf("  %-62s %9.1f\n", "2 servers at once: combined", combined);
  std::printf("ratio 2 servers combined / 1 server (learns/s): %.2f\n",
              combined / (alone.learned / alone.seconds));
  if (alone.failed + runs[0].failed + runs[1].failed > 0) {
    return absl::InternalError("some LearnFace calls failed (above)");
  }
  return absl::OkStatus();
}
#endif  // PMF_BENCH_FLEET_POSTGRES

}  // namespace

std::unique_ptr<face_gallery::GalleryStore> MemoryStore(GallerySnapshot snapshot) {
  return std::make_unique<InMemoryStore>(std::move(snapshot));
}

int RunFleetStore(const FleetGalleryOptions& options, const GallerySnapshot& snapshot) {
#if PMF_BENCH_FLEET_POSTGRES
  double fill_ms = 0;
  core::StatusOr<Database> db = PrepareDatabase(options, snapshot, &fill_ms);
  if (!db.ok()) return Fail(db.status());
  std::printf(
      "start-up from PostgreSQL 15 (%s), %zu identities, %zu embeddings (one binary COPY: %.1f "
      "s)\n",
      db->server ? "a private server on loopback" : "--fleet-postgres", snapshot.identities.size(),
      snapshot.embeddings.size(), fill_ms / 1000.0);
  std::printf("%-64s median_ms   p10_ms   p90_ms\n", "");
  const GalleryConfig config = FleetConfig(options, snapshot);
  if (core::Status timed = TimeStartUp(db->url, config); !timed.ok()) return Fail(timed);
  const auto first_new = static_cast<std::uint32_t>(snapshot.identities.size()) + 10'000'000u;
  if (core::Status timed = TimeLearning(db->url, config, options.learns, first_new); !timed.ok()) {
    return Fail(timed);
  }
  return 0;
#else
  std::printf(
      "fleet gallery from PostgreSQL (start-up, learn throughput): not run, this build has no "
      "PostgresGalleryStore (helper pgstore's branch)\n");
  return 0;
#endif
}

}  // namespace pmf::bench
