// The connection strings of pmf's PostgreSQL stores (store.url): which ones
// are PostgreSQL's, how they read without their password, and libpq's
// options with the defaults every pmf connection uses.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pmf/core/status.h"

namespace pmf::pg {

// libpq connection options, keyword and value, for Session::Connect.
using ConnInfo = std::vector<std::pair<std::string, std::string>>;

// postgresql:// or postgres:// URIs and libpq's key=value strings.
bool IsPostgresUrl(std::string_view url);

// `url` without its password, for logs and messages: the userinfo password
// and a password= query parameter of a URI, the password=... pair of a
// key=value string. Everything else as written.
std::string RedactUrl(std::string_view url);

// libpq's reading of `url`, with kDefaultOptions for what it does not set.
// InvalidArgument naming `what` and the redacted URL for one libpq rejects.
core::StatusOr<ConnInfo> ParseConnInfo(const std::string& url, std::string_view what);

}  // namespace pmf::pg
