// The target models of a fleet (docs/fleet.md): one table in the database
// the servers share (store.url), so a model created through one server
// follows its person through every other. Each call reads the database (a
// model another server created is there at once, one it deleted is gone at
// once); the models themselves are immutable, so a loaded one is cached.
//
// Schema: target_models(id TEXT PRIMARY KEY, name, created_ms,
// frames_received, model_images, representatives, model BYTEA: the bytes of
// target_id::AppearanceModel::Encode, the same versioned format as the
// files of FileTargetStore).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pmf/following/target_store.h"
#include "pmf/postgres/conninfo.h"
#include "pmf/postgres/session.h"

namespace pmf::following {

class PostgresTargetStore final : public TargetStore {
 public:
  // `url` as store.url (a libpq URI or key=value string). Connects and
  // creates the table if missing; a database that cannot be reached is not
  // an error here (the server starts and the calls say UNAVAILABLE until it
  // is back). INVALID_ARGUMENT for a URL libpq cannot parse.
  static core::StatusOr<std::unique_ptr<PostgresTargetStore>> Open(
      const std::string& url, target_id::AppearanceModelConfig config);

  std::string Describe() const override { return describe_; }
  using TargetStore::Create;
  core::StatusOr<TargetModelInfo> Create(const std::string& name, target_id::AppearanceModel model,
                                         std::int64_t now_ms) override;
  core::StatusOr<std::vector<TargetModelInfo>> List() const override;
  core::Status Delete(const std::string& id) override;
  core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> Get(
      const std::string& id) override;
  // Every model of the fleet (pmf-server --wipe), then VACUUM FULL so their
  // bytes leave the table's files too (docs/fleet.md, "Forgetting").
  core::Status Wipe();

 private:
  PostgresTargetStore(pg::ConnInfo conninfo, std::string describe,
                      target_id::AppearanceModelConfig config)
      : TargetStore(std::move(config)),
        conninfo_(std::move(conninfo)),
        describe_(std::move(describe)) {}
  // The connection, made (and the table created) now if there is none or
  // the last one broke. Call with mutex_ held.
  core::StatusOr<pg::Session*> SessionLocked() const;
  // Drops a session whose connection broke, so the next call reconnects.
  core::Status NoteLocked(core::Status status) const;

  const pg::ConnInfo conninfo_;
  const std::string describe_;
  mutable std::mutex mutex_;
  mutable std::unique_ptr<pg::Session> session_;  // guarded by mutex_
  std::map<std::string, std::shared_ptr<const target_id::AppearanceModel>> loaded_;  // mutex_
};

}  // namespace pmf::following
