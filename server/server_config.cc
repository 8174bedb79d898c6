#include "server/server_config.h"

#include <algorithm>
#include <climits>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/config.pb.h"
#include "server/config_fields.h"

namespace pmf::server {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

constexpr std::string_view kProfilesKey = "camera.calibration_profiles";

// `path` as written in the config file, relative to the file's directory
// (`base_dir` is absolute, so the result is too).
std::filesystem::path FromConfigDir(const std::string& path,
                                    const std::filesystem::path& base_dir) {
  const std::filesystem::path written(path);
  return (written.is_absolute() ? written : base_dir / written).lexically_normal();
}

// The message that holds `key`'s last part, and that part. `parent` is null
// when a message on the way is not in the file (reading only).
struct Leaf {
  const Message* parent = nullptr;
  const FieldDescriptor* field = nullptr;
};

core::StatusOr<Leaf> FindLeaf(const Message& root, std::string_view key) {
  const std::vector<std::string> parts = absl::StrSplit(std::string(key), '.');
  const Message* message = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const FieldDescriptor* field = message->GetDescriptor()->FindFieldByName(parts[i]);
    if (field == nullptr || field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE ||
        field->is_repeated()) {
      return absl::InternalError(
          absl::StrCat("config key ", std::string(key), " is not in config.proto"));
    }
    if (!message->GetReflection()->HasField(*message, field)) return Leaf{nullptr, nullptr};
    message = &message->GetReflection()->GetMessage(*message, field);
  }
  const FieldDescriptor* field = message->GetDescriptor()->FindFieldByName(parts.back());
  if (field == nullptr) {
    return absl::InternalError(
        absl::StrCat("config key ", std::string(key), " is not in config.proto"));
  }
  return Leaf{message, field};
}

// The file's value of `leaf`, as it would read in JSON (for messages).
std::string ValueText(const Leaf& leaf) {
  const Message& m = *leaf.parent;
  const auto* r = m.GetReflection();
  const FieldDescriptor* f = leaf.field;
  if (f->is_repeated()) {
    std::vector<std::string> values;
    for (int i = 0; i < r->FieldSize(m, f); ++i) {
      values.push_back(absl::StrCat(r->GetRepeatedDouble(m, f, i)));
    }
    return absl::StrCat("[", absl::StrJoin(values, ", "), "]");
  }
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      return absl::StrCat(r->GetInt32(m, f));
    case FieldDescriptor::CPPTYPE_INT64:
      return absl::StrCat(r->GetInt64(m, f));
    case FieldDescriptor::CPPTYPE_UINT64:
      return absl::StrCat(r->GetUInt64(m, f));
    case FieldDescriptor::CPPTYPE_FLOAT:
      return absl::StrCat(r->GetFloat(m, f));
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return absl::StrCat(r->GetDouble(m, f));
    case FieldDescriptor::CPPTYPE_BOOL:
      return r->GetBool(m, f) ? "true" : "false";
    case FieldDescriptor::CPPTYPE_STRING:
      return absl::StrCat("\"", r->GetString(m, f), "\"");
    default:
      return "?";
  }
}

// Sets every member whose key the file sets, except `skip` (a key left at
// its default, to find which key a failed validation is about).
class FileReader final : public ConfigFieldVisitor {
 public:
  FileReader(const ServerConfigFile& file, const std::filesystem::path& base_dir,
             std::string_view skip)
      : file_(file), base_dir_(base_dir), skip_(skip) {}

  void Int(std::string_view key, int& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_INT32);
    if (leaf != nullptr)
      value = leaf->parent->GetReflection()->GetInt32(*leaf->parent, leaf->field);
  }
  void Int64(std::string_view key, std::int64_t& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_INT64, FieldDescriptor::CPPTYPE_UINT64);
    if (leaf == nullptr) return;
    const auto* r = leaf->parent->GetReflection();
    if (leaf->field->cpp_type() == FieldDescriptor::CPPTYPE_INT64) {
      value = r->GetInt64(*leaf->parent, leaf->field);
      return;
    }
    // Beyond int64 cannot pass validation anyway; clamped so that it fails there.
    const std::uint64_t wide = r->GetUInt64(*leaf->parent, leaf->field);
    value =
        wide > static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<std::int64_t>(wide);
  }
  void Float(std::string_view key, float& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_FLOAT);
    if (leaf != nullptr)
      value = leaf->parent->GetReflection()->GetFloat(*leaf->parent, leaf->field);
  }
  void Double(std::string_view key, double& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_DOUBLE);
    if (leaf != nullptr) {
      value = leaf->parent->GetReflection()->GetDouble(*leaf->parent, leaf->field);
    }
  }
  void Bool(std::string_view key, bool& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_BOOL);
    if (leaf != nullptr) value = leaf->parent->GetReflection()->GetBool(*leaf->parent, leaf->field);
  }
  void Text(std::string_view key, std::string& value) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_STRING);
    if (leaf != nullptr) {
      value = leaf->parent->GetReflection()->GetString(*leaf->parent, leaf->field);
    }
  }
  void Path(std::string_view key, std::filesystem::path& value) override {
    std::string text;
    Text(key, text);
    if (!text.empty()) value = FromConfigDir(text, base_dir_);
  }
  void Doubles(std::string_view key, std::vector<double>& values) override {
    const Leaf* leaf = Set(key, FieldDescriptor::CPPTYPE_DOUBLE);
    if (leaf == nullptr) return;
    const auto* r = leaf->parent->GetReflection();
    values.clear();
    for (int i = 0; i < r->FieldSize(*leaf->parent, leaf->field); ++i) {
      values.push_back(r->GetRepeatedDouble(*leaf->parent, leaf->field, i));
    }
  }
  void Choice(std::string_view key, std::string& name,
              std::span<const std::string_view> names) override {
    std::string chosen = name;
    Text(key, chosen);
    if (std::find(names.begin(), names.end(), chosen) == names.end()) {
      const std::vector<std::string> spellings(names.begin(), names.end());
      Fail(absl::InvalidArgumentError(absl::StrCat(std::string(key), " is \"", chosen, "\"; use ",
                                                   absl::StrJoin(spellings, ", "))));
      return;
    }
    name = chosen;
  }

  const core::Status& status() const { return status_; }
  // Keys the file sets, in visiting order.
  const std::vector<std::string>& set_keys() const { return set_keys_; }

 private:
  // The leaf of `key` when the file sets it (and it is not skipped).
  const Leaf* Set(std::string_view key, FieldDescriptor::CppType type,
                  std::optional<FieldDescriptor::CppType> other_type = std::nullopt) {
    auto leaf = FindLeaf(file_, key);
    if (!leaf.ok()) {
      Fail(leaf.status());
      return nullptr;
    }
    if (leaf->parent == nullptr) return nullptr;
    const FieldDescriptor* field = leaf->field;
    if (field->cpp_type() != type && field->cpp_type() != other_type) {
      Fail(absl::InternalError(
          absl::StrCat("config key ", std::string(key), " has another type in config.proto")));
      return nullptr;
    }
    const auto* r = leaf->parent->GetReflection();
    const bool present = field->is_repeated() ? r->FieldSize(*leaf->parent, field) > 0
                                              : r->HasField(*leaf->parent, field);
    if (!present) return nullptr;
    set_keys_.emplace_back(key);
    if (key == skip_) return nullptr;
    current_ = *leaf;
    return &current_;
  }
  void Fail(core::Status status) {
    if (status_.ok()) status_ = std::move(status);
  }

  const ServerConfigFile& file_;
  const std::filesystem::path& base_dir_;
  std::string_view skip_;
  Leaf current_;
  core::Status status_;
  std::vector<std::string> set_keys_;
};

// Sets every key of the file from the config.
class FileWriter final : public ConfigFieldVisitor {
 public:
  explicit FileWriter(ServerConfigFile* file) : file_(file) {}

  void Int(std::string_view key, int& value) override {
    if (auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_INT32)) {
      leaf->reflection->SetInt32(leaf->message, leaf->field, value);
    }
  }
  void Int64(std::string_view key, std::int64_t& value) override {
    auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_INT64, FieldDescriptor::CPPTYPE_UINT64);
    if (leaf == nullptr) return;
    if (leaf->field->cpp_type() == FieldDescriptor::CPPTYPE_INT64) {
      leaf->reflection->SetInt64(leaf->message, leaf->field, value);
    } else {
      leaf->reflection->SetUInt64(leaf->message, leaf->field,
                                  static_cast<std::uint64_t>(std::max<std::int64_t>(value, 0)));
    }
  }
  void Float(std::string_view key, float& value) override {
    if (auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_FLOAT)) {
      leaf->reflection->SetFloat(leaf->message, leaf->field, value);
    }
  }
  void Double(std::string_view key, double& value) override {
    if (auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_DOUBLE)) {
      leaf->reflection->SetDouble(leaf->message, leaf->field, value);
    }
  }
  void Bool(std::string_view key, bool& value) override {
    if (auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_BOOL)) {
      leaf->reflection->SetBool(leaf->message, leaf->field, value);
    }
  }
  void Text(std::string_view key, std::string& value) override {
    if (auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_STRING)) {
      leaf->reflection->SetString(leaf->message, leaf->field, value);
    }
  }
  void Path(std::string_view key, std::filesystem::path& value) override {
    std::string text = value.string();
    Text(key, text);
  }
  void Doubles(std::string_view key, std::vector<double>& values) override {
    auto* leaf = Mutable(key, FieldDescriptor::CPPTYPE_DOUBLE);
    if (leaf == nullptr) return;
    leaf->reflection->ClearField(leaf->message, leaf->field);
    for (const double value : values)
      leaf->reflection->AddDouble(leaf->message, leaf->field, value);
  }
  void Choice(std::string_view key, std::string& name,
              std::span<const std::string_view> /*names*/) override {
    Text(key, name);
  }

  const core::Status& status() const { return status_; }

 private:
  struct MutableLeaf {
    Message* message = nullptr;
    const google::protobuf::Reflection* reflection = nullptr;
    const FieldDescriptor* field = nullptr;
  };
  MutableLeaf* Mutable(std::string_view key, FieldDescriptor::CppType type,
                       std::optional<FieldDescriptor::CppType> other_type = std::nullopt) {
    const std::vector<std::string> parts = absl::StrSplit(std::string(key), '.');
    Message* message = file_;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const FieldDescriptor* field = message->GetDescriptor()->FindFieldByName(parts[i]);
      const bool last = i + 1 == parts.size();
      if (field == nullptr || (last ? field->cpp_type() != type && field->cpp_type() != other_type
                                    : field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE)) {
        if (status_.ok()) {
          status_ = absl::InternalError(
              absl::StrCat("config key ", std::string(key), " does not match config.proto"));
        }
        return nullptr;
      }
      if (last) {
        current_ = {message, message->GetReflection(), field};
        return &current_;
      }
      message = message->GetReflection()->MutableMessage(message, field);
    }
    return nullptr;
  }

  ServerConfigFile* file_;
  MutableLeaf current_;
  core::Status status_;
};

// Lists the keys VisitConfigFields binds.
class KeyCollector final : public ConfigFieldVisitor {
 public:
  void Int(std::string_view key, int&) override { keys.emplace_back(key); }
  void Int64(std::string_view key, std::int64_t&) override { keys.emplace_back(key); }
  void Float(std::string_view key, float&) override { keys.emplace_back(key); }
  void Double(std::string_view key, double&) override { keys.emplace_back(key); }
  void Bool(std::string_view key, bool&) override { keys.emplace_back(key); }
  void Text(std::string_view key, std::string&) override { keys.emplace_back(key); }
  void Path(std::string_view key, std::filesystem::path&) override { keys.emplace_back(key); }
  void Doubles(std::string_view key, std::vector<double>&) override { keys.emplace_back(key); }
  void Choice(std::string_view key, std::string&, std::span<const std::string_view>) override {
    keys.emplace_back(key);
  }
  std::vector<std::string> keys;
};

void CollectLeafKeys(const google::protobuf::Descriptor& message, const std::string& prefix,
                     std::vector<std::string>* keys) {
  for (int i = 0; i < message.field_count(); ++i) {
    const FieldDescriptor* field = message.field(i);
    const std::string key =
        prefix.empty() ? field->name() : absl::StrCat(prefix, ".", field->name());
    if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && !field->is_map()) {
      CollectLeafKeys(*field->message_type(), key, keys);
    } else {
      keys->push_back(key);
    }
  }
}

core::Status LoadProfiles(const pmf::server::Camera& file, const std::filesystem::path& base_dir,
                          ServerConfig* config) {
  for (const auto& [name, path] : file.calibration_profiles()) {
    if (name.empty()) return absl::InvalidArgumentError("camera.calibration_profiles: empty name");
    if (path.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("camera.calibration_profiles[\"", name, "\"]: empty file path"));
    }
    const std::filesystem::path resolved = FromConfigDir(path, base_dir);
    auto profile = geometry::LoadProfile(resolved.string());
    if (!profile.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("camera.calibration_profiles[\"", name,
                                                     "\"]: ", profile.status().message()));
    }
    config->pipeline.profiles.emplace(name, *std::move(profile));
    config->calibration_profile_files.emplace(name, resolved);
  }
  return absl::OkStatus();
}

// The config the file gives, not yet validated; `skip` stays at its default.
core::StatusOr<ServerConfig> Build(const ServerConfigFile& file,
                                   const std::filesystem::path& base_dir, std::string_view skip,
                                   std::vector<std::string>* set_keys) {
  ServerConfig config;
  FileReader reader(file, base_dir, skip);
  VisitConfigFields(reader, config);
  PMF_RETURN_IF_ERROR(reader.status());
  if (skip != kProfilesKey) PMF_RETURN_IF_ERROR(LoadProfiles(file.camera(), base_dir, &config));
  if (set_keys != nullptr) {
    *set_keys = reader.set_keys();
    if (!file.camera().calibration_profiles().empty()) set_keys->emplace_back(kProfilesKey);
  }
  // An encoded image cannot be larger than the message that carries it.
  if (config.max_message_bytes > 0) {
    config.image_limits.max_encoded_bytes = static_cast<std::size_t>(config.max_message_bytes);
  }
  return config;
}

// `invalid` is why the file's config failed validation. The keys to blame are
// those whose default, alone, gives another outcome: one bad value, or both
// sides of a conflict (min_distance_m above desired_distance_m).
core::Status NameTheKeys(const ServerConfigFile& file, const std::filesystem::path& base_dir,
                         const std::vector<std::string>& set_keys, const core::Status& invalid) {
  std::vector<std::string> blamed;
  for (const std::string& key : set_keys) {
    auto without = Build(file, base_dir, key, nullptr);
    if (!without.ok()) continue;
    const core::Status status = without->Validate();
    if (status.ok() || status.message() != invalid.message()) {
      if (key == kProfilesKey) {
        blamed.emplace_back(key);
        continue;
      }
      auto leaf = FindLeaf(file, key);
      blamed.push_back(
          leaf.ok() && leaf->parent != nullptr ? absl::StrCat(key, " = ", ValueText(*leaf)) : key);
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
    return absl::InvalidArgumentError(absl::StrCat("pose.keep_warm_idle_ms is ",
                                                   keep_warm_idle_ms, "; it must be >= 0 (0 = off)"));
  }
  if (max_request_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_request_ms is ", max_request_ms, "; it must be >= 0 (0 = none)"));
  }
  if (const core::Status status = image_limits.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("limits: ", status.message()));
  }
  PMF_RETURN_IF_ERROR(access.Validate());
  if (const core::Status status = following.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("following: ", status.message()));
  }
  // The gallery's path is filled from the data dir at start when empty.
  identity::GalleryConfig faces = gallery;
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
  pmf::server::ServerConfigFile file;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // a typo must not silently fall back to a default
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &file, options);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config does not match server/config.proto (unknown key, wrong type or bad JSON): ",
        std::string(parsed.message())));
  }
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

}  // namespace pmf::server

namespace pmf::server {

core::StatusOr<std::string> PrintServerConfig(const ServerConfig& config) {
  ServerConfigFile file;
  ServerConfig copy = config;
  FileWriter writer(&file);
  VisitConfigFields(writer, copy);
  PMF_RETURN_IF_ERROR(writer.status());
  for (const auto& [name, path] : config.calibration_profile_files) {
    (*file.mutable_camera()->mutable_calibration_profiles())[name] = path.string();
  }
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string text;
  const auto printed = google::protobuf::util::MessageToJsonString(file, &text, options);
  if (!printed.ok()) return absl::InternalError(std::string(printed.message()));
  return text;
}

std::vector<std::string> ConfigFileKeys() {
  std::vector<std::string> keys;
  CollectLeafKeys(*ServerConfigFile::descriptor(), "", &keys);
  std::sort(keys.begin(), keys.end());
  return keys;
}

std::vector<std::string> BoundConfigKeys() {
  KeyCollector collector;
  ServerConfig config;
  VisitConfigFields(collector, config);
  collector.keys.emplace_back(kProfilesKey);
  std::sort(collector.keys.begin(), collector.keys.end());
  return collector.keys;
}

}  // namespace pmf::server
