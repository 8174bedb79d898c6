# One libpq connection and the connection strings of pmf's PostgreSQL stores
# (docs/fleet.md): the face gallery's and the target models' of a fleet.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
pmf_add_module(NAME postgres
  SRCS src/session.cc src/conninfo.cc
  DEPS pmf::core PkgConfig::LIBPQ
  PRIVATE_DEPS absl::strings)
