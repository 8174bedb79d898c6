// The generic reader of pmf-server's config file: JSON text, parsed with
// protobuf's google.protobuf.Struct, read into whatever a ConfigFieldVisitor
// walk binds (config_fields.h; config_writer.h prints it back). It knows no
// key itself; server_config.cc hands it the walk of ServerConfig::VisitFields.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/struct.pb.h>

#include "pmf/config/config_fields.h"
#include "pmf/core/status.h"

namespace pmf::config {

// Where every key is described; an unknown key's message points there.
inline constexpr std::string_view kConfigReference = "docs/configuration.md";

// The keys a walk visits, in visiting order.
class ConfigKeyLister final : public ConfigFieldVisitor {
 public:
  void Int(std::string_view key, int&) override { Add(key); }
  void Int64(std::string_view key, std::int64_t&) override { Add(key); }
  void Float(std::string_view key, float&) override { Add(key); }
  void Double(std::string_view key, double&) override { Add(key); }
  void Bool(std::string_view key, bool&) override { Add(key); }
  void Text(std::string_view key, std::string&) override { Add(key); }
  void Path(std::string_view key, std::filesystem::path&) override { Add(key); }
  void Paths(std::string_view key, std::map<std::string, std::filesystem::path>&) override {
    Add(key);
  }
  void Doubles(std::string_view key, std::vector<double>&) override { Add(key); }
  void Choice(std::string_view key, std::string&, std::span<const std::string_view>) override {
    Add(key);
  }

  const std::vector<std::string>& keys() const { return keys_; }

 private:
  void Add(std::string_view key) { keys_.emplace_back(key); }
  std::vector<std::string> keys_;
};

// The values a config file sets, by dotted snake_case key.
class ConfigFileValues {
 public:
  // Parses JSON text whose keys are among `keys` (dotted, snake_case), each
  // part written as is or in lowerCamelCase, as protobuf's JSON mapping
  // allows. INVALID_ARGUMENT for bad JSON, an unknown key, a key given twice
  // or a section that is not an object. A null value counts as not set.
  static core::StatusOr<ConfigFileValues> Parse(std::string_view json,
                                                std::span<const std::string> keys);

  // Null when the file does not set `key`.
  const google::protobuf::Value* Find(std::string_view key) const;

 private:
  std::map<std::string, google::protobuf::Value, std::less<>> values_;
};

// A JSON value as written in a file ("1.5", "\"hh\"", "[1, 2]"), for messages.
std::string JsonText(const google::protobuf::Value& value);

// Sets each member whose key the file sets, except `skip` (left as it is).
// The first value of the wrong type or range is status(); integers may be
// written as numbers or as strings, paths are resolved against `base_dir`.
class ConfigFileReader final : public ConfigFieldVisitor {
 public:
  ConfigFileReader(const ConfigFileValues& file, std::filesystem::path base_dir,
                   std::string_view skip = {})
      : file_(file), base_dir_(std::move(base_dir)), skip_(skip) {}

  void Int(std::string_view key, int& value) override;
  void Int64(std::string_view key, std::int64_t& value) override;
  void Float(std::string_view key, float& value) override;
  void Double(std::string_view key, double& value) override;
  void Bool(std::string_view key, bool& value) override;
  void Text(std::string_view key, std::string& value) override;
  void Path(std::string_view key, std::filesystem::path& value) override;
  void Paths(std::string_view key, std::map<std::string, std::filesystem::path>& files) override;
  void Doubles(std::string_view key, std::vector<double>& values) override;
  void Choice(std::string_view key, std::string& name,
              std::span<const std::string_view> names) override;

  const core::Status& status() const { return status_; }
  // The keys the file sets, in visiting order, `skip` included.
  const std::vector<std::string>& set_keys() const { return set_keys_; }

 private:
  // The file's value of `key` when it is to be read.
  const google::protobuf::Value* Take(std::string_view key);
  // `value` as a string, else a wrong-type error for `key`.
  const std::string* String(std::string_view key, const google::protobuf::Value& value);
  void Fail(std::string_view key, const google::protobuf::Value& value, std::string_view wanted);

  const ConfigFileValues& file_;
  std::filesystem::path base_dir_;
  std::string_view skip_;
  core::Status status_;
  std::vector<std::string> set_keys_;
};

}  // namespace pmf::config
