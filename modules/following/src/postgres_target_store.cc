#include "pmf/following/postgres_target_store.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::following {
namespace {

using pg::Param;
using pg::Result;

constexpr const char* kCreateTable = R"sql(
CREATE TABLE IF NOT EXISTS target_models(
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  created_ms BIGINT NOT NULL,
  frames_received BIGINT NOT NULL,
  model_images BIGINT NOT NULL,
  representatives BIGINT NOT NULL,
  model BYTEA NOT NULL)
)sql";

core::Status UnknownModel(const std::string& id) {
  return absl::NotFoundError(absl::StrCat("no target model with id \"", id, "\""));
}

}  // namespace

core::StatusOr<std::unique_ptr<PostgresTargetStore>> PostgresTargetStore::Open(
    const std::string& url, target_id::AppearanceModelConfig config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  PMF_ASSIGN_OR_RETURN(pg::ConnInfo conninfo, pg::ParseConnInfo(url, "target model store url"));
  auto store = std::unique_ptr<PostgresTargetStore>(
      new PostgresTargetStore(std::move(conninfo), pg::RedactUrl(url), std::move(config)));
  std::lock_guard lock(store->mutex_);
  const auto session = store->SessionLocked();
  if (!session.ok() && !absl::IsUnavailable(session.status())) return session.status();
  return store;
}

core::StatusOr<pg::Session*> PostgresTargetStore::SessionLocked() const {
  if (session_ != nullptr && session_->connected()) return session_.get();
  session_.reset();
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<pg::Session> session,
                       pg::Session::Connect(conninfo_, describe_));
  PMF_RETURN_IF_ERROR(session->Exec(kCreateTable));
  session_ = std::move(session);
  return session_.get();
}

core::Status PostgresTargetStore::NoteLocked(core::Status status) const {
  if (session_ != nullptr && !session_->connected()) session_.reset();
  return status;
}

core::StatusOr<TargetModelInfo> PostgresTargetStore::Create(const std::string& name,
                                                            target_id::AppearanceModel model,
                                                            std::int64_t now_ms) {
  PMF_RETURN_IF_ERROR(ValidateTargetName(name));
  const TargetModelInfo info = NewInfo(name, model, now_ms);
  std::lock_guard lock(mutex_);
  PMF_ASSIGN_OR_RETURN(pg::Session * session, SessionLocked());
  const core::StatusOr<Result> inserted = session->Query(
      "INSERT INTO target_models(id, name, created_ms, frames_received, model_images,"
      " representatives, model) VALUES ($1, $2, $3, $4, $5, $6, $7)",
      {Param::Text(info.id), Param::Text(info.name), Param::Int(info.created_ms),
       Param::Int(info.frames_received), Param::Int(info.model_images),
       Param::Int(info.representatives), Param::Bytes(model.Encode())});
  PMF_RETURN_IF_ERROR(NoteLocked(inserted.status()));
  loaded_[info.id] = std::make_shared<const target_id::AppearanceModel>(std::move(model));
  return info;
}

core::StatusOr<std::vector<TargetModelInfo>> PostgresTargetStore::List() const {
  std::lock_guard lock(mutex_);
  PMF_ASSIGN_OR_RETURN(pg::Session * session, SessionLocked());
  const core::StatusOr<Result> rows = session->Query(
      "SELECT id, name, created_ms, frames_received, model_images, representatives"
      " FROM target_models");
  PMF_RETURN_IF_ERROR(NoteLocked(rows.status()));
  std::vector<TargetModelInfo> infos(static_cast<std::size_t>(rows->rows()));
  for (int r = 0; r < rows->rows(); ++r) {
    TargetModelInfo& info = infos[static_cast<std::size_t>(r)];
    info.id = rows->Bytes(r, 0);
    info.name = rows->Bytes(r, 1);
    info.created_ms = rows->Int64(r, 2);
    info.frames_received = static_cast<int>(rows->Int64(r, 3));
    info.model_images = static_cast<int>(rows->Int64(r, 4));
    info.representatives = static_cast<int>(rows->Int64(r, 5));
  }
  SortOldestFirst(infos);
  return infos;
}

core::Status PostgresTargetStore::Delete(const std::string& id) {
  std::lock_guard lock(mutex_);
  PMF_ASSIGN_OR_RETURN(pg::Session * session, SessionLocked());
  const core::StatusOr<Result> deleted =
      session->Query("DELETE FROM target_models WHERE id = $1", {Param::Text(id)});
  PMF_RETURN_IF_ERROR(NoteLocked(deleted.status()));
  // Followers holding it keep their copy; new calls cannot get it.
  loaded_.erase(id);
  if (deleted->Affected() == 0) return UnknownModel(id);
  return absl::OkStatus();
}

core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> PostgresTargetStore::Get(
    const std::string& id) {
  std::lock_guard lock(mutex_);
  PMF_ASSIGN_OR_RETURN(pg::Session * session, SessionLocked());
  // Asked every time: another server may have deleted it.
  const bool cached = loaded_.contains(id);
  const core::StatusOr<Result> row =
      session->Query(cached ? "SELECT 1 FROM target_models WHERE id = $1"
                            : "SELECT model FROM target_models WHERE id = $1",
                     {Param::Text(id)});
  PMF_RETURN_IF_ERROR(NoteLocked(row.status()));
  if (row->rows() == 0) {
    loaded_.erase(id);
    return UnknownModel(id);
  }
  if (cached) return loaded_.at(id);
  PMF_ASSIGN_OR_RETURN(target_id::AppearanceModel model,
                       target_id::AppearanceModel::Decode(
                           row->Bytes(0, 0), absl::StrCat("target model ", id, " in ", describe_)));
  auto shared = std::make_shared<const target_id::AppearanceModel>(std::move(model));
  loaded_[id] = shared;
  return shared;
}

core::Status PostgresTargetStore::Wipe() {
  std::lock_guard lock(mutex_);
  PMF_ASSIGN_OR_RETURN(pg::Session * session, SessionLocked());
  core::Status status = session->Exec("DELETE FROM target_models");
  if (status.ok()) status = session->Exec("VACUUM FULL target_models");
  loaded_.clear();
  return NoteLocked(status);
}

}  // namespace pmf::following
