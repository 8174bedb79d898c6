// The PersonFollowing service's target models on disk: under
// <data-dir>/targets, <id>.model (modules/target_id's versioned file) and
// <id>.info (name, creation time, frames received; a small text file).
// Models are loaded on first use and shared with the Identify and Follow
// calls that hold them, so deleting one does not pull it from under a
// running Follow stream.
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

class TargetStore {
 public:
  // Creates `dir` when missing and reads the .info files in it; a damaged
  // one is skipped (listed in `skipped`), not fatal.
  static core::StatusOr<std::unique_ptr<TargetStore>> Open(const std::filesystem::path& dir,
                                                           target_id::AppearanceModelConfig config);

  // Builds, saves and remembers a model. INVALID_ARGUMENT for a bad name or
  // too few usable frames (from identify).
  core::StatusOr<TargetModelInfo> Create(const std::string& name,
                                         std::span<const target_id::TurnFrame> turn,
                                         std::int64_t now_ms);
  // Saves and remembers a model built elsewhere (a target_id::TurnBuilder
  // fed frame by frame). INVALID_ARGUMENT for a bad name.
  core::StatusOr<TargetModelInfo> Create(const std::string& name, target_id::AppearanceModel model,
                                         std::int64_t now_ms);
  const target_id::AppearanceModelConfig& config() const { return config_; }
  std::vector<TargetModelInfo> List() const;  // oldest first
  // NOT_FOUND for an unknown id.
  core::Status Delete(const std::string& id);
  core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> Get(const std::string& id);

  const std::vector<std::string>& skipped() const { return skipped_; }

 private:
  TargetStore(std::filesystem::path dir, target_id::AppearanceModelConfig config)
      : dir_(std::move(dir)), config_(std::move(config)) {}
  std::filesystem::path ModelPath(const std::string& id) const { return dir_ / (id + ".model"); }
  std::filesystem::path InfoPath(const std::string& id) const { return dir_ / (id + ".info"); }

  std::filesystem::path dir_;
  target_id::AppearanceModelConfig config_;
  mutable std::mutex mutex_;
  std::map<std::string, TargetModelInfo> infos_;  // guarded by mutex_
  std::map<std::string, std::shared_ptr<const target_id::AppearanceModel>> loaded_;  // mutex_
  std::vector<std::string> skipped_;
};

// A model name: 1..100 bytes, no control characters (it goes into a
// one-line-per-field file and into log lines).
core::Status ValidateTargetName(const std::string& name);

}  // namespace pmf::following
