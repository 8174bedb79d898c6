// Who may use the console's pages: with a token configured, only a browser
// that presents it (the login page's HttpOnly cookie, or an Authorization:
// Bearer header, as the CLI sends to pmf-server); and a changing request
// (POST) only from the console's own pages, never from another site.
#pragma once

#include <optional>
#include <string>

#include <httplib.h>

namespace pmf::console {

// The cookie the login page sets; HttpOnly, SameSite=Strict.
inline constexpr char kTokenCookie[] = "pmf_console_token";
// The header every page's POST sends. A cross-site form cannot set a custom
// header, and a cross-site fetch that sets one needs a CORS preflight the
// console never answers, so a POST carrying it came from a console page.
inline constexpr char kPageHeader[] = "X-Pmf-Console";

struct Refusal {
  int http_status = 0;  // 401 or 403
  std::string message;
};

class AccessGuard {
 public:
  // `token` empty: no token asked (the console then listens on loopback).
  explicit AccessGuard(std::string token) : token_(std::move(token)) {}

  bool NeedsToken() const { return !token_.empty(); }
  // True when the request carries the token (always without one).
  bool HasToken(const httplib::Request& request) const;
  // True for the console's own page: the custom header, and an Origin, when
  // the browser sends one, naming the host the request was sent to.
  static bool FromConsolePage(const httplib::Request& request);
  // nullopt = allowed. The login call itself needs no token.
  std::optional<Refusal> Check(const httplib::Request& request) const;
  // True when `candidate` is the token (compared in constant time).
  bool Matches(const std::string& candidate) const;
  // The Set-Cookie value that logs a browser in.
  std::string LoginCookie() const;

 private:
  std::string token_;
};

}  // namespace pmf::console
