#include "server/store_config.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string_view>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace pmf::server {

namespace {

// "postgresql://user:secret@host/db" or "... password=secret ...".
bool HasPassword(std::string_view url) {
  if (url.find("password=") != std::string_view::npos) return true;
  const std::size_t scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos) return false;
  const std::string_view rest = url.substr(scheme_end + 3);
  const std::size_t at = rest.find('@');
  const std::size_t slash = rest.find('/');
  if (at == std::string_view::npos || (slash != std::string_view::npos && slash < at)) return false;
  return rest.substr(0, at).find(':') != std::string_view::npos;
}

}  // namespace

core::Status StoreConfig::Validate() const {
  // It would be printed by --print-config and logged.
  if (HasPassword(url)) {
    return absl::InvalidArgumentError(
        "store.url holds a password; give it in store.password_file (or PGPASSWORD / PGPASSFILE) "
        "instead, so it is never printed or logged");
  }
  return absl::OkStatus();
}

core::Status ExportStorePassword(const StoreConfig& store) {
  // SQLite needs none.
  if (store.password_file.empty() || !store.shared()) return absl::OkStatus();
  std::ifstream in(store.password_file);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string password(absl::StripAsciiWhitespace(text.str()));
  if (!in.good() && !in.eof()) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot read store.password_file ", store.password_file.string()));
  }
  if (password.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "store.password_file ", store.password_file.string(), " is empty or cannot be read"));
  }
  // Overwrites: the config's file wins over an inherited environment.
  ::setenv("PGPASSWORD", password.c_str(), 1);
  return absl::OkStatus();
}

}  // namespace pmf::server
