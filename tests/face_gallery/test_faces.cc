#include "test_faces.h"

#include "test_stores.h"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

namespace pmf::face_gallery::testing {
namespace {

Embedding RandomDirection(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Embedding e;
  double norm2 = 0.0;
  for (float& v : e) {
    v = normal(rng);
    norm2 += double{v} * v;
  }
  const auto scale = static_cast<float>(1.0 / std::sqrt(norm2));
  for (float& v : e) v *= scale;
  return e;
}

}  // namespace

Embedding RandomEmbedding(std::uint32_t seed) { return RandomDirection(seed); }

Embedding AtDistance(const Embedding& base, float distance, std::uint32_t seed) {
  // Seeds far from the RandomEmbedding ones, so the direction is new.
  const Embedding direction = RandomDirection(seed ^ 0x9e3779b9u);
  Embedding e;
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = base[i] + distance * direction[i];
  return e;
}

std::filesystem::path FreshDir(std::string_view name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("pmf_identity_" + std::string(name) + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ForgetDatabasesUnder(dir);
  return dir;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool FileContains(const std::filesystem::path& path, std::string_view needle) {
  return ReadFile(path).find(needle) != std::string::npos;
}

RawDb::RawDb(const std::filesystem::path& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    ADD_FAILURE() << path << ": " << (db_ ? sqlite3_errmsg(db_) : "cannot open");
    sqlite3_close(db_);
    db_ = nullptr;
  }
}

RawDb::~RawDb() { sqlite3_close(db_); }

std::int64_t RawDb::QueryInt(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  std::int64_t value = -1;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    value = sqlite3_column_int64(stmt, 0);
  } else {
    ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
  }
  sqlite3_finalize(stmt);
  return value;
}

std::string RawDb::QueryBytes(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  std::string value;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    const void* data = sqlite3_column_blob(stmt, 0);
    if (data != nullptr) {
      value.assign(static_cast<const char*>(data),
                   static_cast<std::size_t>(sqlite3_column_bytes(stmt, 0)));
    }
  } else {
    ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
  }
  sqlite3_finalize(stmt);
  return value;
}

bool RawDb::Exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    ADD_FAILURE() << sql << ": " << (error ? error : "?");
    sqlite3_free(error);
    return false;
  }
  return true;
}

}  // namespace pmf::face_gallery::testing
