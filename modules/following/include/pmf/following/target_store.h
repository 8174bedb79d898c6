// The PersonFollowing service's target models: TargetStore, kept in files
// under <data-dir>/targets (FileTargetStore, one server) or in the database a
// fleet shares (PostgresTargetStore, docs/fleet.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/target_id/appearance_model.h"

namespace pmf::following {

struct TargetModelInfo {
  std::string id;  // UUID v4
  std::string name;
  int frames_received = 0;
  int model_images = 0;
  int representatives = 0;
  std::int64_t created_ms = 0;  // [ms] Unix epoch
};

// The target models of one server or of a fleet. Models are loaded on first
// use and shared with the Identify and Follow calls that hold them, so
// deleting one does not pull it from under a running Follow stream.
// Thread-safe.
class TargetStore {
 public:
  // The files under `dir` (FileTargetStore): one server.
  static core::StatusOr<std::unique_ptr<TargetStore>> Open(const std::filesystem::path& dir,
                                                           target_id::AppearanceModelConfig config);
  virtual ~TargetStore() = default;

  // Names the store in messages (a directory or a database; no password).
  virtual std::string Describe() const = 0;

  // Builds, saves and remembers a model. INVALID_ARGUMENT for a bad name or
  // too few usable frames (from identify).
  core::StatusOr<TargetModelInfo> Create(const std::string& name,
                                         std::span<const target_id::TurnFrame> turn,
                                         std::int64_t now_ms);
  // Saves and remembers a model built elsewhere (a target_id::TurnBuilder
  // fed frame by frame). INVALID_ARGUMENT for a bad name.
  virtual core::StatusOr<TargetModelInfo> Create(const std::string& name,
                                                 target_id::AppearanceModel model,
                                                 std::int64_t now_ms) = 0;
  const target_id::AppearanceModelConfig& config() const { return config_; }
  // Oldest first. A shared store: UNAVAILABLE while its database cannot be
  // reached.
  virtual core::StatusOr<std::vector<TargetModelInfo>> List() const = 0;
  // NOT_FOUND for an unknown id.
  virtual core::Status Delete(const std::string& id) = 0;
  virtual core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> Get(
      const std::string& id) = 0;

  // Entries that could not be read at Open (logged by the server).
  const std::vector<std::string>& skipped() const { return skipped_; }

 protected:
  explicit TargetStore(target_id::AppearanceModelConfig config) : config_(std::move(config)) {}
  // Model info with the counts of `model`, a new id and `now_ms`.
  static TargetModelInfo NewInfo(const std::string& name, const target_id::AppearanceModel& model,
                                 std::int64_t now_ms);
  // `infos` oldest first (creation time, then id).
  static void SortOldestFirst(std::vector<TargetModelInfo>& infos);

  target_id::AppearanceModelConfig config_;
  std::vector<std::string> skipped_;
};

// Under <data-dir>/targets: <id>.model (modules/target_id's versioned file)
// and <id>.info (name, creation time, frames received; a small text file).
class FileTargetStore final : public TargetStore {
 public:
  // Creates `dir` when missing and reads the .info files in it; a damaged
  // one is skipped (listed in `skipped`), not fatal.
  static core::StatusOr<std::unique_ptr<FileTargetStore>> Open(
      const std::filesystem::path& dir, target_id::AppearanceModelConfig config);

  std::string Describe() const override { return dir_.string(); }
  using TargetStore::Create;
  core::StatusOr<TargetModelInfo> Create(const std::string& name, target_id::AppearanceModel model,
                                         std::int64_t now_ms) override;
  core::StatusOr<std::vector<TargetModelInfo>> List() const override;
  core::Status Delete(const std::string& id) override;
  core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> Get(
      const std::string& id) override;

 private:
  FileTargetStore(std::filesystem::path dir, target_id::AppearanceModelConfig config)
      : TargetStore(std::move(config)), dir_(std::move(dir)) {}
  std::filesystem::path ModelPath(const std::string& id) const { return dir_ / (id + ".model"); }
  std::filesystem::path InfoPath(const std::string& id) const { return dir_ / (id + ".info"); }

  std::filesystem::path dir_;
  mutable std::mutex mutex_;
  std::map<std::string, TargetModelInfo> infos_;  // guarded by mutex_
  std::map<std::string, std::shared_ptr<const target_id::AppearanceModel>> loaded_;  // mutex_
};

// A model name: 1..100 bytes, no control characters (it goes into a
// one-line-per-field file and into log lines).
core::Status ValidateTargetName(const std::string& name);

}  // namespace pmf::following
