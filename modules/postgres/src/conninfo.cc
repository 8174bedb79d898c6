#include "pmf/postgres/conninfo.h"

#include <libpq-fe.h>

#include <algorithm>
#include <cctype>

#include "absl/strings/str_cat.h"

namespace pmf::pg {
namespace {

// libpq options a store sets unless the URL does: connect_timeout [s] so
// a connect to an unreachable host does not hang a caller for the OS's
// minutes; TCP keepalives (idle 5 s, then 3 probes 2 s apart) so a
// LISTENing connection notices a dead peer within ~11 s; tcp_user_timeout
// [ms] bounds a write whose bytes the peer stopped acknowledging.
constexpr std::pair<const char*, const char*> kDefaultOptions[] = {
    {"connect_timeout", "2"},     {"keepalives", "1"},       {"keepalives_idle", "5"},
    {"keepalives_interval", "2"}, {"keepalives_count", "3"}, {"tcp_user_timeout", "5000"},
    {"application_name", "pmf"},
};

bool IsUri(std::string_view url) {
  return url.starts_with("postgresql://") || url.starts_with("postgres://");
}

// libpq's key=value form (its "keyword/value connection string"): at least
// one keyword directly followed, after optional spaces, by '='.
bool IsConninfo(std::string_view url) {
  const std::size_t equals = url.find('=');
  if (equals == std::string_view::npos || url.find("://") != std::string_view::npos) return false;
  std::string_view keyword = url.substr(0, equals);
  while (!keyword.empty() && std::isspace(static_cast<unsigned char>(keyword.back()))) {
    keyword.remove_suffix(1);
  }
  while (!keyword.empty() && std::isspace(static_cast<unsigned char>(keyword.front()))) {
    keyword.remove_prefix(1);
  }
  if (keyword.empty()) return false;
  for (char c : keyword) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

// user:password@host -> user@host, in the URI's authority (before the path).
std::string RedactUri(std::string_view url) {
  const std::size_t scheme_end = url.find("://") + 3;
  const std::size_t authority_end = url.find_first_of("/?", scheme_end);
  const std::string_view authority = url.substr(
      scheme_end, authority_end == std::string_view::npos ? url.npos : authority_end - scheme_end);
  std::string out(url.substr(0, scheme_end));
  const std::size_t at = authority.rfind('@');
  if (at != std::string_view::npos) {
    const std::string_view userinfo = authority.substr(0, at);
    out += userinfo.substr(0, userinfo.find(':'));
    out += authority.substr(at);
  } else {
    out += authority;
  }
  if (authority_end == std::string_view::npos) return out;
  const std::string_view rest = url.substr(authority_end);
  const std::size_t question = rest.find('?');
  out += rest.substr(0, question);
  if (question == std::string_view::npos) return out;
  std::string_view query = rest.substr(question + 1);
  char separator = '?';
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    if (!pair.starts_with("password=")) {
      out.push_back(separator);
      out += pair;
      separator = '&';
    }
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
  }
  return out;
}

// Drops the password pair of a key=value string, its value quoted ('...',
// backslash escapes) or bare, as libpq reads it.
std::string RedactConninfo(std::string_view url) {
  std::string out;
  std::size_t i = 0;
  const auto space = [&](std::size_t at) {
    return at < url.size() && std::isspace(static_cast<unsigned char>(url[at]));
  };
  while (i < url.size()) {
    const std::size_t start = i;
    while (space(i)) ++i;
    const std::size_t key_start = i;
    while (i < url.size() && url[i] != '=' && !space(i)) ++i;
    const std::string_view key = url.substr(key_start, i - key_start);
    while (space(i)) ++i;
    if (i < url.size() && url[i] == '=') ++i;
    while (space(i)) ++i;
    if (i < url.size() && url[i] == '\'') {
      for (++i; i < url.size() && url[i] != '\''; ++i) {
        if (url[i] == '\\') ++i;
      }
      ++i;
    } else {
      while (i < url.size() && !space(i)) {
        if (url[i] == '\\') ++i;
        ++i;
      }
    }
    if (key != "password") out += url.substr(start, std::min(i, url.size()) - start);
  }
  const std::size_t first = out.find_first_not_of(' ');
  return first == std::string::npos ? "" : out.substr(first);
}

}  // namespace

bool IsPostgresUrl(std::string_view url) { return IsUri(url) || IsConninfo(url); }

std::string RedactUrl(std::string_view url) {
  if (IsUri(url)) return RedactUri(url);
  if (IsConninfo(url)) return RedactConninfo(url);
  return std::string(url);
}

core::StatusOr<ConnInfo> ParseConnInfo(const std::string& url, std::string_view what) {
  char* error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(url.c_str(), &error);
  if (parsed == nullptr) {
    const std::string message = error != nullptr ? error : "out of memory";
    PQfreemem(error);
    return absl::InvalidArgumentError(absl::StrCat(std::string(what), " \"", RedactUrl(url),
                                                   "\" is not a PostgreSQL URL: ", message));
  }
  ConnInfo conninfo;
  for (const PQconninfoOption* option = parsed; option->keyword != nullptr; ++option) {
    if (option->val != nullptr) conninfo.emplace_back(option->keyword, option->val);
  }
  PQconninfoFree(parsed);
  for (const auto& [keyword, value] : kDefaultOptions) {
    const bool set = std::any_of(conninfo.begin(), conninfo.end(),
                                 [&](const auto& option) { return option.first == keyword; });
    if (!set) conninfo.emplace_back(keyword, value);
  }
  return conninfo;
}

}  // namespace pmf::pg
