#include "pmf/config/config_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>

#include <google/protobuf/util/json_util.h>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace pmf::config {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

// protobuf's JSON name of a field: "max_side" -> "maxSide".
std::string LowerCamelCase(std::string_view snake) {
  std::string camel;
  bool capitalize = false;
  for (const char c : snake) {
    if (c == '_') {
      capitalize = true;
    } else {
      camel.push_back(capitalize ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
                                 : c);
      capitalize = false;
    }
  }
  return camel;
}

// Debian's Abseil has its own string_view, which its StrCat and StrSplit
// take instead of std::string_view: these three keep keys std.
std::string Join(std::string_view section, std::string_view name) {
  std::string key(section);
  if (!key.empty()) key += '.';
  return key += name;
}

std::vector<std::string_view> SplitKey(std::string_view key) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

std::string JoinNames(std::span<const std::string_view> names) {
  std::string joined;
  for (const std::string_view name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

// Every key and section there is, under each spelling a file may use.
struct KeyTree {
  struct Node {
    std::string key;  // dotted snake_case
    bool leaf = false;
  };
  std::map<std::string, Node, std::less<>> by_spelling;  // "pose.inputWidth" -> pose.input_width

  explicit KeyTree(std::span<const std::string> keys) {
    for (const std::string& key : keys) {
      const std::vector<std::string_view> parts = SplitKey(key);
      std::string parent;
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const Node node{Join(parent, parts[i]), i + 1 == parts.size()};
        by_spelling.emplace(node.key, node);
        by_spelling.emplace(Join(parent, LowerCamelCase(parts[i])), node);
        parent = node.key;
      }
    }
  }
};

core::Status UnknownKey(std::string_view spelled) {
  return absl::InvalidArgumentError(absl::StrCat("unknown config key ", std::string(spelled),
                                                 " (every key is listed in ",
                                                 std::string(kConfigReference), ")"));
}

// Flattens `object` (the section `section`, "" at the top) into `values`.
core::Status Flatten(const Struct& object, const std::string& section, const KeyTree& tree,
                     std::map<std::string, Value, std::less<>>* values) {
  // Sorted, so that the first error named does not depend on hashing.
  std::vector<std::string> names;
  for (const auto& [name, value] : object.fields()) names.push_back(name);
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    const Value& value = object.fields().at(name);
    const std::string spelled = Join(section, name);
    const auto node = tree.by_spelling.find(spelled);
    if (node == tree.by_spelling.end()) return UnknownKey(spelled);
    const std::string& key = node->second.key;
    if (value.kind_case() == Value::kNullValue) continue;
    if (node->second.leaf) {
      if (!values->emplace(key, value).second) {
        return absl::InvalidArgumentError(
            absl::StrCat(key, " is set twice (as written and in lowerCamelCase)"));
      }
      continue;
    }
    if (value.kind_case() != Value::kStructValue) {
      return absl::InvalidArgumentError(
          absl::StrCat(key, " is ", JsonText(value), "; it must be an object of keys"));
    }
    PMF_RETURN_IF_ERROR(Flatten(value.struct_value(), key, tree, values));
  }
  return absl::OkStatus();
}

// A number written as a number or as a string ("1.5", "NaN", "Infinity").
std::optional<double> AsNumber(const Value& value) {
  if (value.kind_case() == Value::kNumberValue) return value.number_value();
  if (value.kind_case() != Value::kStringValue) return std::nullopt;
  const std::string& text = value.string_value();
  if (text == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (text == "Infinity") return std::numeric_limits<double>::infinity();
  if (text == "-Infinity") return -std::numeric_limits<double>::infinity();
  double number = 0;
  if (!absl::SimpleAtod(text, &number) || !std::isfinite(number)) return std::nullopt;
  return number;
}

// An integer in [min, max], written as an integral number or as a string.
std::optional<std::int64_t> AsInteger(const Value& value, std::int64_t min, std::int64_t max) {
  std::int64_t integer = 0;
  if (value.kind_case() == Value::kStringValue) {
    if (!absl::SimpleAtoi(value.string_value(), &integer)) return std::nullopt;
  } else if (value.kind_case() == Value::kNumberValue) {
    const double number = value.number_value();
    // 2^63 is a double; every integral double below it fits an int64.
    if (!(number == std::trunc(number) && number >= -9223372036854775808.0 &&
          number < 9223372036854775808.0)) {
      return std::nullopt;
    }
    integer = static_cast<std::int64_t>(number);
  } else {
    return std::nullopt;
  }
  if (integer < min || integer > max) return std::nullopt;
  return integer;
}

// `path` as written in the config file, relative to the file's directory
// (`base_dir` is absolute, so the result is too).
std::filesystem::path FromConfigDir(const std::string& path,
                                    const std::filesystem::path& base_dir) {
  const std::filesystem::path written(path);
  return (written.is_absolute() ? written : base_dir / written).lexically_normal();
}

}  // namespace

std::string JsonText(const Value& value) {
  // A list as pmf's messages always wrote one, "[2, 1]"; protobuf writes "[2,1]".
  if (value.kind_case() == Value::kListValue) {
    std::string text = "[";
    for (const Value& item : value.list_value().values()) {
      if (text.size() > 1) text += ", ";
      text += JsonText(item);
    }
    return text + "]";
  }
  std::string text;
  if (!google::protobuf::util::MessageToJsonString(value, &text).ok()) return "?";
  return text;
}

core::StatusOr<ConfigFileValues> ConfigFileValues::Parse(std::string_view json,
                                                         std::span<const std::string> keys) {
  Struct file;
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &file);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("config is not a JSON object: ", std::string(parsed.message())));
  }
  ConfigFileValues values;
  PMF_RETURN_IF_ERROR(Flatten(file, "", KeyTree(keys), &values.values_));
  return values;
}

const Value* ConfigFileValues::Find(std::string_view key) const {
  const auto found = values_.find(key);
  return found == values_.end() ? nullptr : &found->second;
}

const Value* ConfigFileReader::Take(std::string_view key) {
  const Value* value = file_.Find(key);
  if (value == nullptr) return nullptr;
  set_keys_.emplace_back(key);
  return key == skip_ ? nullptr : value;
}

void ConfigFileReader::Fail(std::string_view key, const Value& value, std::string_view wanted) {
  if (status_.ok()) {
    status_ = absl::InvalidArgumentError(absl::StrCat(std::string(key), " is ", JsonText(value),
                                                      "; it must be ", std::string(wanted)));
  }
}

const std::string* ConfigFileReader::String(std::string_view key, const Value& value) {
  if (value.kind_case() == Value::kStringValue) return &value.string_value();
  Fail(key, value, "a string");
  return nullptr;
}

void ConfigFileReader::Int(std::string_view key, int& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const auto integer =
      AsInteger(*file_value, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (!integer) return Fail(key, *file_value, "a 32-bit integer");
  value = static_cast<int>(*integer);
}

void ConfigFileReader::Int64(std::string_view key, std::int64_t& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const auto integer = AsInteger(*file_value, std::numeric_limits<std::int64_t>::min(),
                                 std::numeric_limits<std::int64_t>::max());
  if (!integer) return Fail(key, *file_value, "a 64-bit integer (a number or a string)");
  value = *integer;
}

void ConfigFileReader::Float(std::string_view key, float& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const auto number = AsNumber(*file_value);
  if (!number ||
      (std::isfinite(*number) && std::abs(*number) > std::numeric_limits<float>::max())) {
    return Fail(key, *file_value, "a number in a float's range");
  }
  value = static_cast<float>(*number);
}

void ConfigFileReader::Double(std::string_view key, double& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const auto number = AsNumber(*file_value);
  if (!number) return Fail(key, *file_value, "a number");
  value = *number;
}

void ConfigFileReader::Bool(std::string_view key, bool& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  if (file_value->kind_case() != Value::kBoolValue) return Fail(key, *file_value, "true or false");
  value = file_value->bool_value();
}

void ConfigFileReader::Text(std::string_view key, std::string& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  if (const std::string* text = String(key, *file_value)) value = *text;
}

void ConfigFileReader::Path(std::string_view key, std::filesystem::path& value) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const std::string* text = String(key, *file_value);
  if (text != nullptr && !text->empty()) value = FromConfigDir(*text, base_dir_);
}

void ConfigFileReader::Paths(std::string_view key,
                             std::map<std::string, std::filesystem::path>& files) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  if (file_value->kind_case() != Value::kStructValue) {
    return Fail(key, *file_value, "an object of names and file paths");
  }
  files.clear();
  for (const auto& [name, path] : file_value->struct_value().fields()) {
    const std::string* text = String(std::string(key) + "[\"" + name + "\"]", path);
    if (text == nullptr) return;
    // An empty path stays empty, for the loader to name.
    files[name] = text->empty() ? std::filesystem::path() : FromConfigDir(*text, base_dir_);
  }
}

void ConfigFileReader::Doubles(std::string_view key, std::vector<double>& values) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  if (file_value->kind_case() != Value::kListValue) {
    return Fail(key, *file_value, "a list of numbers");
  }
  std::vector<double> read;
  for (const Value& item : file_value->list_value().values()) {
    const auto number = AsNumber(item);
    if (!number) return Fail(key, *file_value, "a list of numbers");
    read.push_back(*number);
  }
  values = std::move(read);
}

void ConfigFileReader::Choice(std::string_view key, std::string& name,
                              std::span<const std::string_view> names) {
  const Value* file_value = Take(key);
  if (file_value == nullptr) return;
  const std::string* chosen = String(key, *file_value);
  if (chosen == nullptr) return;
  if (std::find(names.begin(), names.end(), *chosen) == names.end()) {
    if (status_.ok()) {
      status_ = absl::InvalidArgumentError(
          absl::StrCat(std::string(key), " is \"", *chosen, "\"; use ", JoinNames(names)));
    }
    return;
  }
  name = *chosen;
}

}  // namespace pmf::config
