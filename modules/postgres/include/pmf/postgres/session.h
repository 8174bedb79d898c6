// One libpq connection for pmf's PostgreSQL stores (the face gallery's and
// the target models' of a fleet, docs/fleet.md): statements with parameters,
// results in binary format (a 512-byte vector comes as 512 bytes, not 1026
// hex characters), and libpq errors mapped to the store's Status codes.
#pragma once

#include <libpq-fe.h>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"

namespace pmf::pg {

// A statement parameter: text (also numbers and booleans, in their text
// form) or raw bytes for a BYTEA column.
struct Param {
  static Param Text(std::string_view text) { return {std::string(text), false, false}; }
  static Param Bytes(std::string_view bytes) { return {std::string(bytes), true, false}; }
  static Param Int(std::int64_t value) { return {std::to_string(value), false, false}; }
  static Param Bool(bool value) { return {value ? "t" : "f", false, false}; }
  static Param Null() { return {{}, false, true}; }
  std::string value;
  bool binary = false;
  bool null = false;
};

// A PGresult, cleared with its owner; its fields decoded from binary format.
class Result {
 public:
  explicit Result(PGresult* result) : result_(result, &PQclear) {}
  int rows() const { return PQntuples(result_.get()); }
  bool IsNull(int row, int column) const { return PQgetisnull(result_.get(), row, column) != 0; }
  std::string_view Bytes(int row, int column) const;  // TEXT and BYTEA
  std::int64_t Int64(int row, int column) const;      // BIGINT (int8)
  bool Bool(int row, int column) const;               // BOOLEAN
  // Rows affected by an INSERT, UPDATE or DELETE.
  std::int64_t Affected() const;

 private:
  std::unique_ptr<PGresult, decltype(&PQclear)> result_;
};

class Session {
 public:
  // `keywords`/`values`: libpq connection options; `describe` names the
  // database in errors. Unavailable when it cannot be reached.
  static core::StatusOr<std::unique_ptr<Session>> Connect(
      const std::vector<std::pair<std::string, std::string>>& options, std::string describe);
  ~Session() { PQfinish(conn_); }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // A statement without parameters or results (BEGIN, VACUUM, LISTEN ...).
  core::Status Exec(const std::string& sql);
  // A statement with parameters; its rows in binary format.
  core::StatusOr<Result> Query(const std::string& sql, std::initializer_list<Param> params = {});
  core::StatusOr<Result> Query(const std::string& sql, const std::vector<Param>& params);
  // ROLLBACK, best effort (after a failed statement or a failed COMMIT).
  void Rollback();

  // False once the connection is lost: the store drops and reconnects it.
  bool connected() const { return PQstatus(conn_) == CONNECTION_OK; }
  PGconn* conn() const { return conn_; }
  const std::string& describe() const { return describe_; }

  // The Status for a failed statement: Unavailable for a lost connection or
  // a server that is shutting down, starting or full; AlreadyExists for a
  // unique key; Internal with the server's message otherwise.
  core::Status Error(const PGresult* result, std::string_view what) const;

 private:
  Session(PGconn* conn, std::string describe) : conn_(conn), describe_(std::move(describe)) {}

  PGconn* conn_;
  std::string describe_;
};

}  // namespace pmf::pg
