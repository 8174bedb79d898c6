// Every key of pmf-server's config file (server/config.proto) bound to the
// ServerConfig member it sets. Reading a file and printing the effective
// config (--print-config) both walk this one list, so a key cannot be read
// without being printed, or printed under another name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "server/server_config.h"

namespace pmf::server {

// Called once per key, with the key as a dotted path into config.proto
// ("limits.max_pixels", "following.sift.ratio") and the member it binds.
// A reader overwrites the member when the file sets the key; a writer copies
// the member into the file.
class ConfigFieldVisitor {
 public:
  virtual ~ConfigFieldVisitor() = default;
  virtual void Int(std::string_view key, int& value) = 0;
  virtual void Int64(std::string_view key, std::int64_t& value) = 0;
  virtual void Float(std::string_view key, float& value) = 0;
  virtual void Double(std::string_view key, double& value) = 0;
  virtual void Bool(std::string_view key, bool& value) = 0;
  virtual void Text(std::string_view key, std::string& value) = 0;
  // A file named relative to the config file's directory; held absolute.
  virtual void Path(std::string_view key, std::filesystem::path& value) = 0;
  virtual void Doubles(std::string_view key, std::vector<double>& values) = 0;
  // `name` is one of `names` (an enum's spelling in the file).
  virtual void Choice(std::string_view key, std::string& name,
                      std::span<const std::string_view> names) = 0;
};

// Visits every key except camera.calibration_profiles (a map of files that
// are loaded, handled by server_config.cc).
void VisitConfigFields(ConfigFieldVisitor& visitor, ServerConfig& config);

}  // namespace pmf::server
