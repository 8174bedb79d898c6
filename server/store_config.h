// Where the server keeps what it learns (docs/fleet.md): the face gallery in
// SQLite in the data dir (the default, one server), or in a PostgreSQL
// database shared by a fleet of servers.
#pragma once

#include <filesystem>
#include <string>

#include "pmf/core/status.h"

namespace pmf::server {

struct StoreConfig {
  // Empty: <data-dir>/faces.db (SQLite). A libpq URI
  // (postgresql://user@host:port/db) or key=value string: the shared store.
  // No password here (the effective config is printed and logged): libpq
  // reads PGPASSWORD / PGPASSFILE, or give password_file.
  std::string url;
  // A file holding the database password (surrounding whitespace ignored),
  // e.g. a container secret; read at start into libpq's PGPASSWORD.
  // Relative to the config file; ignored without url.
  std::filesystem::path password_file;

  bool shared() const { return !url.empty(); }

  template <class Fields>
  void VisitFields(Fields& f) {
    f("url", url);
    f("password_file", password_file);
  }
  core::Status Validate() const;
};

// Reads password_file, when set, into PGPASSWORD for libpq. FailedPrecondition
// naming the file when it cannot be read or is empty.
core::Status ExportStorePassword(const StoreConfig& store);

}  // namespace pmf::server
