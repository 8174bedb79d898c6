// A real PostgreSQL server for tests (issue 22: the shared store), started
// from Debian's postgresql-15 binaries in a private temp folder and stopped
// with it: its own data dir, a free loopback port, its Unix socket in the same
// folder, trust authentication for one role. Nothing outside the folder is
// touched and nothing listens beyond 127.0.0.1.
//
// As root (CI runs as root) initdb refuses to run, so the folder is given to
// the `postgres` user the Debian package creates and every server command runs
// through `runuser -u postgres`; as any other user the commands run directly.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pmf/core/status.h"

namespace pmf::store::testing {

class PostgresServer {
 public:
  // initdb + start. The binaries: $PMF_PG_BIN, else /usr/lib/postgresql/15/bin.
  static core::StatusOr<PostgresServer> Start();

  PostgresServer(PostgresServer&& other) noexcept;
  PostgresServer& operator=(PostgresServer&&) = delete;
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;
  // Stops the server (fast shutdown) and removes the folder.
  ~PostgresServer();

  // A fast shutdown (committed transactions are on disk, sessions are cut).
  core::Status Stop();
  // Starts it again on the same data dir and port, after Stop().
  core::Status Restart();
  bool running() const { return running_; }

  // libpq key=value connection string for database `postgres` as role `pmf`.
  std::string ConnectionString() const;
  int port() const { return port_; }
  const std::filesystem::path& folder() const { return folder_; }

 private:
  PostgresServer(std::filesystem::path folder, std::filesystem::path bin, int port, bool as_root)
      : folder_(std::move(folder)), bin_(std::move(bin)), port_(port), as_root_(as_root) {}

  core::Status InitDb();
  core::Status StartServer();
  // Runs `argv` (argv[0] a binary of bin_), as postgres when root; its output
  // goes to <folder>/commands.log, whose tail is in the error.
  core::Status Run(std::vector<std::string> argv) const;

  std::filesystem::path folder_;
  std::filesystem::path bin_;
  int port_ = 0;
  bool as_root_ = false;
  bool running_ = false;
};

}  // namespace pmf::store::testing
