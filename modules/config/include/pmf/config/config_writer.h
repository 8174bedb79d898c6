// pmf-server's effective config as a config file (--print-config): the
// generic writer over whatever a ConfigFieldVisitor walk binds; config_file.h
// reads the same text back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/config/config_fields.h"

namespace pmf::config {

// Every visited member as JSON text: sections in the order first visited,
// two-space indents, no final newline. Integers that a double holds exactly
// (up to 2^53) are numbers, larger 64-bit ones strings; floats and doubles
// are the shortest text that reads back as the same value.
class ConfigFileWriter final : public ConfigFieldVisitor {
 public:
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

  std::string Json() const;

 private:
  struct Node {
    std::string name;
    std::string json;  // a leaf's value; empty for a section
    std::vector<Node> children;
  };
  // The node of a dotted key, made (with its sections) when new.
  Node& At(std::string_view key);
  static void Print(const Node& node, int depth, std::string* out);

  Node root_;
};

}  // namespace pmf::config
