#include "pmf/config/config_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace pmf::config {
namespace {

std::string Quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += absl::StrCat("\\u00", absl::Hex(static_cast<unsigned char>(c), absl::kZeroPad2));
        } else {
          out.push_back(c);
        }
    }
  }
  return out + "\"";
}

// The largest integer below which every integer is a double: 2^53.
constexpr double kExactIntegers = 9007199254740992.0;

// The shortest text that reads back as `value`; JSON has no NaN or
// infinity, so those are the strings protobuf's JSON mapping uses.
template <class Floating>
std::string ShortestText(Floating value) {
  if (std::isnan(value)) return "\"NaN\"";
  if (std::isinf(value)) return value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  char buffer[64];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  return std::string(buffer, end);
}

}  // namespace

ConfigFileWriter::Node& ConfigFileWriter::At(std::string_view key) {
  Node* node = &root_;
  for (std::size_t start = 0; start <= key.size();) {
    const std::size_t dot = std::min(key.find('.', start), key.size());
    const std::string_view part = key.substr(start, dot - start);
    start = dot + 1;
    auto child = std::find_if(node->children.begin(), node->children.end(),
                              [&](const Node& c) { return c.name == part; });
    if (child == node->children.end()) {
      node->children.push_back(Node{std::string(part), {}, {}});
      child = node->children.end() - 1;
    }
    node = &*child;
  }
  return *node;
}

void ConfigFileWriter::Int(std::string_view key, int& value) { At(key).json = absl::StrCat(value); }

void ConfigFileWriter::Int64(std::string_view key, std::int64_t& value) {
  const bool exact = std::abs(static_cast<double>(value)) <= kExactIntegers;
  At(key).json = exact ? absl::StrCat(value) : Quoted(absl::StrCat(value));
}

void ConfigFileWriter::Float(std::string_view key, float& value) {
  At(key).json = ShortestText(value);
}

void ConfigFileWriter::Double(std::string_view key, double& value) {
  At(key).json = ShortestText(value);
}

void ConfigFileWriter::Bool(std::string_view key, bool& value) {
  At(key).json = value ? "true" : "false";
}

void ConfigFileWriter::Text(std::string_view key, std::string& value) {
  At(key).json = Quoted(value);
}

void ConfigFileWriter::Path(std::string_view key, std::filesystem::path& value) {
  At(key).json = Quoted(value.string());
}

void ConfigFileWriter::Paths(std::string_view key,
                             std::map<std::string, std::filesystem::path>& files) {
  Node& section = At(key);
  for (const auto& [name, path] : files) {
    section.children.push_back(Node{name, Quoted(path.string()), {}});
  }
}

void ConfigFileWriter::Doubles(std::string_view key, std::vector<double>& values) {
  std::vector<std::string> items;
  for (const double value : values) items.push_back(ShortestText(value));
  At(key).json = absl::StrCat("[", absl::StrJoin(items, ", "), "]");
}

void ConfigFileWriter::Choice(std::string_view key, std::string& name,
                              std::span<const std::string_view> /*names*/) {
  At(key).json = Quoted(name);
}

void ConfigFileWriter::Print(const Node& node, int depth, std::string* out) {
  if (!node.json.empty()) {
    *out += node.json;
    return;
  }
  if (node.children.empty()) {
    *out += "{}";
    return;
  }
  const std::string indent(2 * (depth + 1), ' ');
  *out += "{\n";
  for (std::size_t i = 0; i < node.children.size(); ++i) {
    *out += indent + Quoted(node.children[i].name) + ": ";
    Print(node.children[i], depth + 1, out);
    *out += i + 1 < node.children.size() ? ",\n" : "\n";
  }
  *out += std::string(2 * depth, ' ') + "}";
}

std::string ConfigFileWriter::Json() const {
  std::string out;
  Print(root_, 0, &out);
  return out;
}

}  // namespace pmf::config
