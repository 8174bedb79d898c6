#include "test_stores.h"

#include <libpq-fe.h>
#include <sqlite3.h>

#include <cstdlib>
#include <optional>
#include <set>

#include <gtest/gtest.h>

#include "pmf/face_gallery/postgres_gallery_store.h"
#include "pmf/face_gallery/sqlite_gallery_store.h"
#include "postgres_server.h"
#include "test_faces.h"

namespace pmf::face_gallery::testing {
namespace {

std::set<std::string>& CreatedPaths() {
  static std::set<std::string> paths;
  return paths;
}

// FNV-1a 64: a database name from the path that a forked child computes
// alike (std::hash promises no such thing).
std::string DatabaseName(const std::filesystem::path& path) {
  std::uint64_t hash = 0xcbf29ce484222325u;
  for (unsigned char c : path.string()) hash = (hash ^ c) * 0x100000001b3u;
  char name[32];
  std::snprintf(name, sizeof(name), "g_%016llx", static_cast<unsigned long long>(hash));
  return name;
}

std::string ConnInfo(const store::testing::PostgresServer& server, const std::string& database) {
  return "host=127.0.0.1 port=" + std::to_string(server.port()) +
         " user=pmf connect_timeout=5 dbname=" + database;
}

// Runs `sql` on a fresh session to database `database`; false + failure.
bool ExecOn(const std::string& conninfo, const std::string& sql) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  bool ok = PQstatus(conn) == CONNECTION_OK;
  if (ok) {
    PGresult* result = PQexec(conn, sql.c_str());
    ok = PQresultStatus(result) == PGRES_COMMAND_OK || PQresultStatus(result) == PGRES_TUPLES_OK;
    PQclear(result);
  }
  if (!ok) ADD_FAILURE() << sql << ": " << PQerrorMessage(conn);
  PQfinish(conn);
  return ok;
}

}  // namespace

bool UsePostgres() {
  const char* chosen = std::getenv("PMF_TEST_GALLERY_STORE");
  if (chosen != nullptr && std::string_view(chosen) == "postgres") return true;
  if (chosen != nullptr && std::string_view(chosen) == "sqlite") return false;
  return kPostgresByDefault;
}

store::testing::PostgresServer* SharedPostgres() {
  static std::optional<store::testing::PostgresServer> server;
  static bool tried = false;
  if (!tried) {
    tried = true;
    auto started = store::testing::PostgresServer::Start();
    if (started.ok()) {
      server.emplace(std::move(*started));
    } else {
      ADD_FAILURE() << "test PostgreSQL: " << started.status();
    }
  }
  if (!server) ADD_FAILURE() << "no test PostgreSQL server";
  return server ? &*server : nullptr;
}

std::string PostgresUrlFor(const std::filesystem::path& path) {
  store::testing::PostgresServer* server = SharedPostgres();
  if (server == nullptr) return "host=/nonexistent";
  const std::string database = DatabaseName(path);
  if (CreatedPaths().insert(path.string()).second) {
    const std::string admin = ConnInfo(*server, "postgres");
    ExecOn(admin, "DROP DATABASE IF EXISTS " + database + " WITH (FORCE)");
    ExecOn(admin, "CREATE DATABASE " + database);
  }
  return ConnInfo(*server, database);
}

void ForgetDatabasesUnder(const std::filesystem::path& dir) {
  std::set<std::string>& paths = CreatedPaths();
  const std::string prefix = dir.string();
  for (auto it = paths.begin(); it != paths.end();) {
    it = it->starts_with(prefix) ? paths.erase(it) : std::next(it);
  }
}

core::StatusOr<std::unique_ptr<GalleryStore>> OpenTestStore(const std::filesystem::path& path) {
  if (UsePostgres()) {
    PMF_ASSIGN_OR_RETURN(auto store, PostgresGalleryStore::Open(PostgresUrlFor(path)));
    return std::unique_ptr<GalleryStore>(std::move(store));
  }
  PMF_ASSIGN_OR_RETURN(auto store, SqliteGalleryStore::Open(path));
  return std::unique_ptr<GalleryStore>(std::move(store));
}

core::StatusOr<std::unique_ptr<Gallery>> OpenTestGallery(const GalleryConfig& config) {
  if (config.path.empty()) return Gallery::Open(config);  // its own InvalidArgument
  PMF_ASSIGN_OR_RETURN(auto store, OpenTestStore(config.path));
  return Gallery::Open(config, std::move(store));
}

struct RawStore::Impl {
  std::optional<RawDb> sqlite;
  PGconn* postgres = nullptr;
};

RawStore::RawStore(const std::filesystem::path& path, bool postgres)
    : impl_(std::make_unique<Impl>()) {
  if (!postgres) {
    impl_->sqlite.emplace(path);
    return;
  }
  impl_->postgres = PQconnectdb(PostgresUrlFor(path).c_str());
  if (PQstatus(impl_->postgres) != CONNECTION_OK) {
    ADD_FAILURE() << "raw PostgreSQL session: " << PQerrorMessage(impl_->postgres);
  }
}

RawStore::~RawStore() {
  if (impl_->postgres != nullptr) PQfinish(impl_->postgres);
}

std::string RawStore::QueryBytes(const std::string& sql) {
  if (impl_->sqlite) return impl_->sqlite->QueryBytes(sql);
  PGresult* result = PQexecParams(impl_->postgres, sql.c_str(), 0, nullptr, nullptr, nullptr,
                                  nullptr, /*resultFormat=binary*/ 1);
  std::string value;
  if (PQresultStatus(result) == PGRES_TUPLES_OK && PQntuples(result) > 0) {
    value.assign(PQgetvalue(result, 0, 0), static_cast<std::size_t>(PQgetlength(result, 0, 0)));
  } else {
    ADD_FAILURE() << sql << ": " << PQerrorMessage(impl_->postgres);
  }
  PQclear(result);
  return value;
}

std::int64_t RawStore::QueryInt(const std::string& sql) {
  if (impl_->sqlite) return impl_->sqlite->QueryInt(sql);
  PGresult* result = PQexec(impl_->postgres, sql.c_str());
  std::int64_t value = -1;
  if (PQresultStatus(result) == PGRES_TUPLES_OK && PQntuples(result) > 0) {
    value = std::strtoll(PQgetvalue(result, 0, 0), nullptr, 10);
  } else {
    ADD_FAILURE() << sql << ": " << PQerrorMessage(impl_->postgres);
  }
  PQclear(result);
  return value;
}

bool RawStore::Exec(const std::string& sql) {
  if (impl_->sqlite) return impl_->sqlite->Exec(sql);
  PGresult* result = PQexec(impl_->postgres, sql.c_str());
  const bool ok =
      PQresultStatus(result) == PGRES_COMMAND_OK || PQresultStatus(result) == PGRES_TUPLES_OK;
  if (!ok) ADD_FAILURE() << sql << ": " << PQerrorMessage(impl_->postgres);
  PQclear(result);
  return ok;
}

std::string RawStore::BlobLiteral(std::string_view bytes) const {
  std::string hex;
  for (unsigned char c : bytes) {
    constexpr char kHex[] = "0123456789abcdef";
    hex.push_back(kHex[c >> 4]);
    hex.push_back(kHex[c & 15]);
  }
  return impl_->sqlite ? "x'" + hex + "'" : "'\\x" + hex + "'::bytea";
}

bool RawStore::IntegrityOk() {
  if (impl_->sqlite) return impl_->sqlite->QueryBytes("PRAGMA integrity_check") == "ok";
  return QueryInt(
             "SELECT count(*) FROM embeddings e LEFT JOIN identities i ON i.id = e.identity_id "
             "WHERE i.id IS NULL") == 0;
}

void RawStore::FlushToDisk() {
  if (impl_->postgres != nullptr) Exec("CHECKPOINT");
}

std::vector<std::filesystem::path> StoreFiles(const std::filesystem::path& path) {
  if (!UsePostgres()) {
    return {path, path.string() + "-wal", path.string() + "-shm", path.string() + "-journal"};
  }
  std::vector<std::filesystem::path> files;
  store::testing::PostgresServer* server = SharedPostgres();
  if (server == nullptr) return files;
  const std::filesystem::path data = server->folder() / "data";
  // Other tests' databases on this server may hold the same synthetic faces.
  const std::string oid =
      std::to_string(RawStore(path).QueryInt("SELECT oid FROM pg_database WHERE datname = "
                                             "current_database()"));
  for (auto it = std::filesystem::recursive_directory_iterator(data);
       it != std::filesystem::recursive_directory_iterator(); ++it) {
    const bool other_database =
        it->path().parent_path() == data / "base" && it->path().filename() != oid;
    if (it->is_directory() && (it->path().filename() == "pg_wal" || other_database)) {
      it.disable_recursion_pending();
    } else if (it->is_regular_file()) {
      files.push_back(it->path());
    }
  }
  return files;
}

std::vector<std::filesystem::path> WalFiles() {
  std::vector<std::filesystem::path> files;
  store::testing::PostgresServer* server = UsePostgres() ? SharedPostgres() : nullptr;
  if (server == nullptr) return files;
  for (const auto& entry :
       std::filesystem::directory_iterator(server->folder() / "data" / "pg_wal")) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  return files;
}

}  // namespace pmf::face_gallery::testing
