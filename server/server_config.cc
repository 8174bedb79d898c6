#include "server/server_config.h"

#include <algorithm>
#include <climits>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "pmf/config/config_fields.h"
#include "pmf/config/config_file.h"
#include "pmf/config/config_writer.h"

namespace pmf::server {
namespace {

using config::ConfigFields;
using config::ConfigFileReader;
using config::ConfigFileValues;
using config::ConfigFileWriter;
using config::ConfigKeyLister;
using config::JsonText;

constexpr std::string_view kProfilesKey = "camera.calibration_profiles";

core::Status LoadProfiles(ServerConfig* config) {
  for (const auto& [name, path] : config->calibration_profile_files) {
    if (name.empty()) return absl::InvalidArgumentError("camera.calibration_profiles: empty name");
    if (path.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("camera.calibration_profiles[\"", name, "\"]: empty file path"));
    }
    auto profile = geometry::LoadProfile(path.string());
    if (!profile.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("camera.calibration_profiles[\"", name,
                                                     "\"]: ", profile.status().message()));
    }
    config->pipeline.profiles.emplace(name, *std::move(profile));
  }
  return absl::OkStatus();
}

// The config the file gives, not yet validated; `skip` stays at its default.
core::StatusOr<ServerConfig> Build(const ConfigFileValues& file,
                                   const std::filesystem::path& base_dir, std::string_view skip,
                                   std::vector<std::string>* set_keys) {
  ServerConfig config;
  ConfigFileReader reader(file, base_dir, skip);
  VisitConfigFields(reader, config);
  PMF_RETURN_IF_ERROR(reader.status());
  PMF_RETURN_IF_ERROR(LoadProfiles(&config));
  if (set_keys != nullptr) *set_keys = reader.set_keys();
  // An encoded image cannot be larger than the message that carries it.
  if (config.max_message_bytes > 0) {
    config.image_limits.max_encoded_bytes = static_cast<std::size_t>(config.max_message_bytes);
  }
  return config;
}

// `invalid` is why the file's config failed validation. The keys to blame are
// those whose default, alone, gives another outcome: one bad value, or both
// sides of a conflict (min_distance_m above desired_distance_m).
core::Status NameTheKeys(const ConfigFileValues& file, const std::filesystem::path& base_dir,
                         const std::vector<std::string>& set_keys, const core::Status& invalid) {
  std::vector<std::string> blamed;
  for (const std::string& key : set_keys) {
    auto without = Build(file, base_dir, key, nullptr);
    if (!without.ok()) continue;
    const core::Status status = without->Validate();
    if (status.ok() || status.message() != invalid.message()) {
      // A map of files is named without its value.
      blamed.push_back(key == kProfilesKey ? key
                                           : absl::StrCat(key, " = ", JsonText(*file.Find(key))));
    }
  }
  if (blamed.empty()) return invalid;
  return absl::InvalidArgumentError(
      absl::StrCat(absl::StrJoin(blamed, ", "), ": ", invalid.message()));
}

}  // namespace

core::Status ServerConfig::Validate() const {
  // gRPC takes the receive limit as an int.
  if (max_message_bytes <= 0 || max_message_bytes > INT_MAX) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limits.max_message_bytes is ", max_message_bytes, "; it must be in [1, ", INT_MAX, "]"));
  }
  if (max_concurrent_analyses < 1) {
    return absl::InvalidArgumentError(absl::StrCat("limits.max_concurrent_analyses is ",
                                                   max_concurrent_analyses, "; it must be >= 1"));
  }
  if (max_queued_analyses < 0 || max_queue_wait_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_queued_analyses (", max_queued_analyses,
                     ") and limits.max_queue_wait_ms (", max_queue_wait_ms, ") must be >= 0"));
  }
  if (keep_warm_idle_ms < 0) {
    return absl::InvalidArgumentError(absl::StrCat("pose.keep_warm_idle_ms is ", keep_warm_idle_ms,
                                                   "; it must be >= 0 (0 = off)"));
  }
  if (max_request_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_request_ms is ", max_request_ms, "; it must be >= 0 (0 = none)"));
  }
  if (const core::Status status = image_limits.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("limits: ", status.message()));
  }
  PMF_RETURN_IF_ERROR(access.Validate());
  PMF_RETURN_IF_ERROR(watch.Validate());
  PMF_RETURN_IF_ERROR(store.Validate());
  if (const core::Status status = following.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("following: ", status.message()));
  }
  // The gallery's path is filled from the data dir at start when empty.
  face_gallery::GalleryConfig faces = gallery;
  if (faces.path.empty()) faces.path = "faces.db";
  if (const core::Status status = faces.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("faces: ", status.message()));
  }
  if (const core::Status status = pipeline.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("pipeline settings: ", status.message()));
  }
  return tracking.Validate();
}

core::StatusOr<ServerConfig> ParseServerConfig(std::string_view json,
                                               const std::filesystem::path& base_dir) {
  const std::vector<std::string> keys = BoundConfigKeys();
  PMF_ASSIGN_OR_RETURN(const ConfigFileValues file, ConfigFileValues::Parse(json, keys));
  const std::filesystem::path absolute_base =
      std::filesystem::absolute(base_dir).lexically_normal();
  std::vector<std::string> set_keys;
  PMF_ASSIGN_OR_RETURN(ServerConfig config, Build(file, absolute_base, "", &set_keys));
  if (const core::Status valid = config.Validate(); !valid.ok()) {
    return NameTheKeys(file, absolute_base, set_keys, valid);
  }
  return config;
}

core::StatusOr<ServerConfig> LoadServerConfig(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("cannot read config file ", path.string()));
  }
  std::ostringstream text;
  text << in.rdbuf();
  auto config = ParseServerConfig(text.str(), std::filesystem::absolute(path).parent_path());
  if (!config.ok()) {
    return absl::Status(config.status().code(), absl::StrCat("config file ", path.string(), ": ",
                                                             config.status().message()));
  }
  return config;
}

core::StatusOr<std::string> PrintServerConfig(const ServerConfig& config) {
  ServerConfig copy = config;
  ConfigFileWriter writer;
  VisitConfigFields(writer, copy);
  return writer.Json();
}

void VisitConfigFields(ConfigFieldVisitor& visitor, ServerConfig& config) {
  ConfigFields fields(visitor);
  config.VisitFields(fields);
}

std::vector<std::string> BoundConfigKeys() {
  ConfigKeyLister lister;
  ServerConfig config;
  VisitConfigFields(lister, config);
  std::vector<std::string> keys = lister.keys();
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace pmf::server
