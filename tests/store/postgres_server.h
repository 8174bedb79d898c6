// A real PostgreSQL server for tests (issue 22: the shared store), started
// from Debian's postgresql-15 binaries in a private temp folder and stopped
// with it: its own data dir, a free loopback port, its Unix socket in the same
// folder, trust authentication for one role. Nothing outside the folder is
// touched and nothing listens beyond 127.0.0.1.
//
// As root (CI runs as root) initdb refuses to run, so the folder is given to
// the `postgres` user the Debian package creates and initdb runs through
// `runuser -u postgres`; as any other user the commands run directly.
//
// The server dies with the test: postgres is this process's own child (not
// daemonized by pg_ctl) with PR_SET_PDEATHSIG = SIGQUIT, PostgreSQL's
// immediate shutdown, so a test killed by ctest's timeout, a crash or SIGKILL
// takes its server with it. The signal follows the thread that started the
// server: start it from a thread that outlives it (gtest's main thread).
// What such a kill leaves in the temp dir, Start() removes: every
// pmf-pg-* folder whose owning process is gone (its `owner` file), after a
// SIGQUIT to a postmaster still running there.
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
  // Forks postgres itself and waits until postmaster.pid says "ready".
  core::Status StartServer();
  core::Status WaitUntilReady();
  // Runs `argv` (argv[0] a binary of bin_), as postgres when root; its output
  // goes to <folder>/commands.log, whose tail is in the error.
  core::Status Run(std::vector<std::string> argv) const;

  std::filesystem::path folder_;
  std::filesystem::path bin_;
  int port_ = 0;
  bool as_root_ = false;
  bool running_ = false;
  int postmaster_ = 0;  // pid of the postgres child while running
};

}  // namespace pmf::store::testing
