// How pmf-server's config file meets the config structs. Each struct names
// its own keys in a member template, `template <class Fields> void
// VisitFields(Fields& f)`, calling
//   f("input_width", input_width);                  // a value
//   f("backend", backend, kBackendNames);           // an enum, by its spellings
//   f.Section("decoder", decoder);                  // "decoder.<its keys>"
//   f.Prefix("second_look_", small_people);         // "second_look_<its keys>"
// ConfigFields is that `f`: it turns each call into one ConfigFieldVisitor
// call with the whole dotted key, so reading a file and listing the keys
// (config_file.h) and printing the effective config (config_writer.h) all
// walk the same calls: a key cannot be read without being printed and
// documented.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/spellings.h"

namespace pmf::config {

// Called once per key, with the whole dotted key ("limits.max_pixels",
// "following.sift.ratio") and the member it binds. A reader overwrites the
// member when the file sets the key; a writer copies the member into the file.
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
  // Files by name, each like Path (camera.calibration_profiles).
  virtual void Paths(std::string_view key, std::map<std::string, std::filesystem::path>& files) = 0;
  virtual void Doubles(std::string_view key, std::vector<double>& values) = 0;
  // `name` is one of `names` (an enum's spelling in the file).
  virtual void Choice(std::string_view key, std::string& name,
                      std::span<const std::string_view> names) = 0;
};

// The `f` a config struct's VisitFields is given.
class ConfigFields {
 public:
  explicit ConfigFields(ConfigFieldVisitor& visitor, std::string prefix = {})
      : visitor_(visitor), prefix_(std::move(prefix)) {}

  void operator()(std::string_view key, int& value) { visitor_.Int(Key(key), value); }
  void operator()(std::string_view key, std::int64_t& value) { visitor_.Int64(Key(key), value); }
  void operator()(std::string_view key, float& value) { visitor_.Float(Key(key), value); }
  void operator()(std::string_view key, double& value) { visitor_.Double(Key(key), value); }
  void operator()(std::string_view key, bool& value) { visitor_.Bool(Key(key), value); }
  void operator()(std::string_view key, std::string& value) { visitor_.Text(Key(key), value); }
  void operator()(std::string_view key, std::filesystem::path& value) {
    visitor_.Path(Key(key), value);
  }
  void operator()(std::string_view key, std::map<std::string, std::filesystem::path>& files) {
    visitor_.Paths(Key(key), files);
  }
  void operator()(std::string_view key, std::vector<double>& values) {
    visitor_.Doubles(Key(key), values);
  }

  // An enum member, written in the file as one of the spellings in `names`.
  template <class Enum, std::size_t N>
  void operator()(std::string_view key, Enum& value,
                  const std::array<std::pair<Enum, std::string_view>, N>& names) {
    std::array<std::string_view, N> spellings;
    for (std::size_t i = 0; i < N; ++i) spellings[i] = names[i].second;
    std::string name(core::SpellingOf(names, value));
    visitor_.Choice(Key(key), name, spellings);
    if (const auto chosen = core::FromSpelling(names, name)) value = *chosen;
  }

  // `config`'s keys under "<name>.".
  template <class Config>
  void Section(std::string_view name, Config& config) {
    Prefix(std::string(name) + ".", config);
  }
  // `config`'s keys, each preceded by `prefix` (which may hold dots).
  template <class Config>
  void Prefix(std::string_view prefix, Config& config) {
    ConfigFields inner(visitor_, prefix_ + std::string(prefix));
    config.VisitFields(inner);
  }

 private:
  std::string Key(std::string_view key) const { return prefix_ + std::string(key); }

  ConfigFieldVisitor& visitor_;
  std::string prefix_;
};

}  // namespace pmf::config
