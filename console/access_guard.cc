#include "access_guard.h"

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace pmf::console {
namespace {

// The value of cookie `name` in a Cookie header ("a=1; b=2"), or "".
std::string CookieValue(const std::string& header, absl::string_view name) {
  for (absl::string_view part : absl::StrSplit(header, ';')) {
    part = absl::StripAsciiWhitespace(part);
    if (absl::ConsumePrefix(&part, name) && absl::ConsumePrefix(&part, "=")) {
      return std::string(part);
    }
  }
  return "";
}

}  // namespace

bool AccessGuard::Matches(const std::string& candidate) const {
  if (candidate.size() != token_.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < token_.size(); ++i) {
    difference |= static_cast<unsigned char>(candidate[i] ^ token_[i]);
  }
  return difference == 0;
}

bool AccessGuard::HasToken(const httplib::Request& request) const {
  if (token_.empty()) return true;
  const std::string authorization = request.get_header_value("Authorization");  // owned: a copy
  absl::string_view bearer = authorization;
  if (absl::ConsumePrefix(&bearer, "Bearer ") && Matches(std::string(bearer))) return true;
  return Matches(CookieValue(request.get_header_value("Cookie"), kTokenCookie));
}

bool AccessGuard::FromConsolePage(const httplib::Request& request) {
  if (request.get_header_value(kPageHeader) != "1") return false;
  if (!request.has_header("Origin")) return true;  // same-origin fetches may omit it
  const std::string origin = request.get_header_value("Origin");
  const std::string host = request.get_header_value("Host");
  return !host.empty() && (origin == "http://" + host || origin == "https://" + host);
}

std::optional<Refusal> AccessGuard::Check(const httplib::Request& request) const {
  const bool changing = request.method != "GET" && request.method != "HEAD";
  if (changing && !FromConsolePage(request)) {
    return Refusal{403, "changing requests are taken only from the console's own pages"};
  }
  if (request.path == "/api/login" || HasToken(request)) return std::nullopt;
  return Refusal{401, "this console needs its token: log in on its page"};
}

std::string AccessGuard::LoginCookie() const {
  return std::string(kTokenCookie) + "=" + token_ + "; Path=/; HttpOnly; SameSite=Strict";
}

}  // namespace pmf::console
