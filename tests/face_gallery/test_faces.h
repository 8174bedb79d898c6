// Synthetic face descriptors, scratch directories and raw SQLite access for
// the identity tests.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "pmf/face_gallery/embedding.h"

namespace pmf::face_gallery::testing {

// A unit-length descriptor from `seed`, like dlib's (its descriptors have
// norm ~1). Two random ones are ~1.41 apart, far beyond the 0.6 threshold.
Embedding RandomEmbedding(std::uint32_t seed);
// `base` moved `distance` (L2) in a random direction from `seed`.
Embedding AtDistance(const Embedding& base, float distance, std::uint32_t seed);

// An empty directory under the gtest temp dir, unique to this process.
std::filesystem::path FreshDir(std::string_view name);
// The file's bytes, "" when it does not exist.
std::string ReadFile(const std::filesystem::path& path);
// True when `needle` occurs anywhere in the file (false for a missing file).
bool FileContains(const std::filesystem::path& path, std::string_view needle);

// A direct SQLite connection for checking what is on disk (creates the file
// if missing). Only while no Gallery holds the file: it is locked exclusively.
class RawDb {
 public:
  explicit RawDb(const std::filesystem::path& path);
  ~RawDb();
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  bool ok() const { return db_ != nullptr; }
  // One integer (first column of the first row); -1 and a gtest failure on error.
  std::int64_t QueryInt(const std::string& sql);
  // First column of the first row as bytes; "" and a gtest failure on error.
  std::string QueryBytes(const std::string& sql);
  // Runs statements; false and a gtest failure on error.
  bool Exec(const std::string& sql);

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace pmf::face_gallery::testing
