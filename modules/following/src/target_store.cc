#include "pmf/following/target_store.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "pmf/core/uuid.h"

namespace pmf::following {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kInfoMagic = "pmf-target-info 1";

std::string FormatInfo(const TargetModelInfo& info) {
  std::ostringstream out;
  out << kInfoMagic << "\nname=" << info.name << "\ncreated_ms=" << info.created_ms
      << "\nframes_received=" << info.frames_received << "\nmodel_images=" << info.model_images
      << "\nrepresentatives=" << info.representatives << "\n";
  return out.str();
}

core::StatusOr<TargetModelInfo> ParseInfo(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != kInfoMagic) {
    return absl::InvalidArgumentError(absl::StrCat(path.string(), ": not a target info file"));
  }
  TargetModelInfo info;
  info.id = path.stem().string();
  std::map<std::string, std::string> fields;
  while (std::getline(in, line)) {
    const auto equals = line.find('=');
    if (equals != std::string::npos) fields[line.substr(0, equals)] = line.substr(equals + 1);
  }
  try {
    info.name = fields.at("name");
    info.created_ms = std::stoll(fields.at("created_ms"));
    info.frames_received = std::stoi(fields.at("frames_received"));
    info.model_images = std::stoi(fields.at("model_images"));
    info.representatives = std::stoi(fields.at("representatives"));
  } catch (const std::exception&) {
    return absl::InvalidArgumentError(absl::StrCat(path.string(), ": a field is missing or bad"));
  }
  return info;
}

// Temp file + rename: a crash leaves the old file or the new one, never half.
core::Status WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path temp = fs::path(path.string() + ".tmp");
  {
    std::ofstream out(temp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) return absl::InternalError(absl::StrCat("cannot write ", temp.string()));
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec)
    return absl::InternalError(
        absl::StrCat("cannot rename to ", path.string(), ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace

core::Status ValidateTargetName(const std::string& name) {
  constexpr std::size_t kMaxNameBytes = 100;
  if (name.empty() || name.size() > kMaxNameBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("target model name must be 1..", kMaxNameBytes, " bytes"));
  }
  if (std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    return absl::InvalidArgumentError("target model name must not contain control characters");
  }
  return absl::OkStatus();
}

core::StatusOr<std::unique_ptr<TargetStore>> TargetStore::Open(
    const fs::path& dir, target_id::AppearanceModelConfig config) {
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<FileTargetStore> store,
                       FileTargetStore::Open(dir, std::move(config)));
  return std::unique_ptr<TargetStore>(std::move(store));
}

core::StatusOr<TargetModelInfo> TargetStore::Create(const std::string& name,
                                                    std::span<const target_id::TurnFrame> turn,
                                                    std::int64_t now_ms) {
  PMF_RETURN_IF_ERROR(ValidateTargetName(name));
  PMF_ASSIGN_OR_RETURN(target_id::AppearanceModel model,
                       target_id::AppearanceModel::Build(turn, config_));
  return Create(name, std::move(model), now_ms);
}

TargetModelInfo TargetStore::NewInfo(const std::string& name,
                                     const target_id::AppearanceModel& model, std::int64_t now_ms) {
  TargetModelInfo info;
  info.id = core::NewUuidV4();
  info.name = name;
  info.created_ms = now_ms;
  info.frames_received = model.turn_frames();
  info.model_images = static_cast<int>(model.size());
  info.representatives = static_cast<int>(model.representatives().size());
  return info;
}

void TargetStore::SortOldestFirst(std::vector<TargetModelInfo>& infos) {
  std::sort(infos.begin(), infos.end(), [](const TargetModelInfo& a, const TargetModelInfo& b) {
    return a.created_ms != b.created_ms ? a.created_ms < b.created_ms : a.id < b.id;
  });
}

core::StatusOr<std::unique_ptr<FileTargetStore>> FileTargetStore::Open(
    const fs::path& dir, target_id::AppearanceModelConfig config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot create target model directory ", dir.string(), ": ", ec.message()));
  }
  auto store = std::unique_ptr<FileTargetStore>(new FileTargetStore(dir, std::move(config)));
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".info") continue;
    auto info = ParseInfo(entry.path());
    if (info.ok() && fs::is_regular_file(store->ModelPath(info->id))) {
      store->infos_[info->id] = *std::move(info);
    } else {
      store->skipped_.push_back(entry.path().string());
    }
  }
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot list ", dir.string(), ": ", ec.message()));
  }
  return store;
}

core::StatusOr<TargetModelInfo> FileTargetStore::Create(const std::string& name,
                                                        target_id::AppearanceModel model,
                                                        std::int64_t now_ms) {
  PMF_RETURN_IF_ERROR(ValidateTargetName(name));
  const TargetModelInfo info = NewInfo(name, model, now_ms);
  // The model first: an .info without its model is skipped at Open.
  PMF_RETURN_IF_ERROR(model.Save(ModelPath(info.id)));
  PMF_RETURN_IF_ERROR(WriteAtomically(InfoPath(info.id), FormatInfo(info)));
  std::lock_guard lock(mutex_);
  infos_[info.id] = info;
  loaded_[info.id] = std::make_shared<const target_id::AppearanceModel>(std::move(model));
  return info;
}

core::StatusOr<std::vector<TargetModelInfo>> FileTargetStore::List() const {
  std::vector<TargetModelInfo> infos;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, info] : infos_) infos.push_back(info);
  }
  SortOldestFirst(infos);
  return infos;
}

core::Status FileTargetStore::Delete(const std::string& id) {
  std::lock_guard lock(mutex_);
  if (infos_.erase(id) == 0) {
    return absl::NotFoundError(absl::StrCat("no target model with id \"", id, "\""));
  }
  loaded_.erase(id);
  std::error_code ec;
  fs::remove(InfoPath(id), ec);
  fs::remove(ModelPath(id), ec);
  if (ec)
    return absl::InternalError(absl::StrCat("cannot delete target model ", id, ": ", ec.message()));
  return absl::OkStatus();
}

core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> FileTargetStore::Get(
    const std::string& id) {
  std::lock_guard lock(mutex_);
  if (infos_.count(id) == 0) {
    return absl::NotFoundError(absl::StrCat("no target model with id \"", id, "\""));
  }
  if (auto it = loaded_.find(id); it != loaded_.end()) return it->second;
  PMF_ASSIGN_OR_RETURN(target_id::AppearanceModel model,
                       target_id::AppearanceModel::Load(ModelPath(id)));
  auto shared = std::make_shared<const target_id::AppearanceModel>(std::move(model));
  loaded_[id] = shared;
  return shared;
}

}  // namespace pmf::following
