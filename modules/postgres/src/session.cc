#include "pmf/postgres/session.h"

#include <cstring>

#include "absl/strings/str_cat.h"

namespace pmf::pg {
namespace {

// PostgreSQL's binary format sends integers big-endian (network order).
std::int64_t BigEndian(const char* bytes, int length) {
  std::uint64_t value = 0;
  for (int i = 0; i < length; ++i) value = (value << 8) | static_cast<unsigned char>(bytes[i]);
  // Sign-extend a 2- or 4-byte integer.
  const int shift = 64 - 8 * length;
  return shift == 0 ? static_cast<std::int64_t>(value)
                    : static_cast<std::int64_t>(value << shift) >> shift;
}

// SQLSTATEs (PostgreSQL appendix A) that mean "not now" rather than "wrong":
// class 08 connection exception; 57P01-57P03 admin/crash shutdown and "the
// database system is starting up"; 53300 too many connections; 57014 a
// statement cancelled by statement_timeout (the database did not answer).
bool IsUnavailable(std::string_view sqlstate) {
  return sqlstate.starts_with("08") || sqlstate.starts_with("57P") || sqlstate == "53300" ||
         sqlstate == "57014";
}

std::string Trimmed(const char* message) {
  std::string text = message == nullptr ? "" : message;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

}  // namespace

std::string_view Result::Bytes(int row, int column) const {
  return {PQgetvalue(result_.get(), row, column),
          static_cast<std::size_t>(PQgetlength(result_.get(), row, column))};
}

std::int64_t Result::Int64(int row, int column) const {
  const int length = PQgetlength(result_.get(), row, column);
  if (length != 2 && length != 4 && length != 8) return 0;
  return BigEndian(PQgetvalue(result_.get(), row, column), length);
}

bool Result::Bool(int row, int column) const {
  return PQgetlength(result_.get(), row, column) == 1 &&
         PQgetvalue(result_.get(), row, column)[0] != 0;
}

std::int64_t Result::Affected() const {
  const char* tuples = PQcmdTuples(result_.get());
  return tuples == nullptr || *tuples == '\0' ? 0 : std::strtoll(tuples, nullptr, 10);
}

core::StatusOr<std::unique_ptr<Session>> Session::Connect(
    const std::vector<std::pair<std::string, std::string>>& options, std::string describe) {
  std::vector<const char*> keywords;
  std::vector<const char*> values;
  for (const auto& [keyword, value] : options) {
    keywords.push_back(keyword.c_str());
    values.push_back(value.c_str());
  }
  keywords.push_back(nullptr);
  values.push_back(nullptr);
  PGconn* conn = PQconnectdbParams(keywords.data(), values.data(), /*expand_dbname=*/0);
  if (conn == nullptr) {
    return absl::ResourceExhaustedError(absl::StrCat(describe, ": cannot connect: no memory"));
  }
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = Trimmed(PQerrorMessage(conn));
    PQfinish(conn);
    return absl::UnavailableError(
        absl::StrCat("face gallery database ", describe, " cannot be reached: ", message));
  }
  return std::unique_ptr<Session>(new Session(conn, std::move(describe)));
}

core::Status Session::Error(const PGresult* result, std::string_view what) const {
  const char* state = result == nullptr ? nullptr : PQresultErrorField(result, PG_DIAG_SQLSTATE);
  const std::string sqlstate = state == nullptr ? "" : state;
  const std::string message = Trimmed(result != nullptr && *PQresultErrorMessage(result) != '\0'
                                          ? PQresultErrorMessage(result)
                                          : PQerrorMessage(conn_));
  const std::string text =
      absl::StrCat("face gallery database ", describe_, ": ", std::string(what), ": ", message,
                   sqlstate.empty() ? "" : " (SQLSTATE ", sqlstate, sqlstate.empty() ? "" : ")");
  if (!connected() || IsUnavailable(sqlstate)) return absl::UnavailableError(text);
  if (sqlstate == "23505") return absl::AlreadyExistsError(text);
  return absl::InternalError(text);
}

core::Status Session::Exec(const std::string& sql) {
  PGresult* raw = PQexec(conn_, sql.c_str());
  const Result result(raw);
  const ExecStatusType status = PQresultStatus(raw);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) return Error(raw, sql);
  return absl::OkStatus();
}

core::StatusOr<Result> Session::Query(const std::string& sql, std::initializer_list<Param> params) {
  return Query(sql, std::vector<Param>(params));
}

core::StatusOr<Result> Session::Query(const std::string& sql, const std::vector<Param>& params) {
  std::vector<const char*> values;
  std::vector<int> lengths;
  std::vector<int> formats;
  for (const Param& param : params) {
    values.push_back(param.null ? nullptr : param.value.data());
    lengths.push_back(static_cast<int>(param.value.size()));
    formats.push_back(param.binary ? 1 : 0);
  }
  PGresult* raw = PQexecParams(conn_, sql.c_str(), static_cast<int>(params.size()),
                               /*paramTypes=*/nullptr, values.data(), lengths.data(),
                               formats.data(), /*resultFormat=binary*/ 1);
  Result result(raw);
  const ExecStatusType status = PQresultStatus(raw);
  if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) return Error(raw, sql);
  return result;
}

void Session::Rollback() { PQclear(PQexec(conn_, "ROLLBACK")); }

}  // namespace pmf::pg
