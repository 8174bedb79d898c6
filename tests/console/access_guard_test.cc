#include "access_guard.h"

#include <gtest/gtest.h>

namespace pmf::console {
namespace {

httplib::Request Get(const std::string& path) {
  httplib::Request request;
  request.method = "GET";
  request.path = path;
  return request;
}

httplib::Request PagePost(const std::string& path) {
  httplib::Request request;
  request.method = "POST";
  request.path = path;
  request.set_header("Host", "127.0.0.1:8080");
  request.set_header(kPageHeader, "1");
  return request;
}

TEST(AccessGuardTest, WithoutTokenEveryReadIsAllowed) {
  const AccessGuard guard("");
  EXPECT_FALSE(guard.NeedsToken());
  EXPECT_FALSE(guard.Check(Get("/api/faces")).has_value());
}

TEST(AccessGuardTest, WithTokenPagesAndApiNeedIt) {
  const AccessGuard guard("s3cret");
  const std::optional<Refusal> refusal = guard.Check(Get("/api/faces"));
  ASSERT_TRUE(refusal.has_value());
  EXPECT_EQ(refusal->http_status, 401);
  EXPECT_TRUE(guard.Check(Get("/")).has_value());
}

TEST(AccessGuardTest, BearerHeaderOrLoginCookieCarriesTheToken) {
  const AccessGuard guard("s3cret");
  httplib::Request bearer = Get("/api/faces");
  bearer.set_header("Authorization", "Bearer s3cret");
  EXPECT_FALSE(guard.Check(bearer).has_value());
  httplib::Request cookie = Get("/api/faces");
  cookie.set_header("Cookie", "other=1; pmf_console_token=s3cret");
  EXPECT_FALSE(guard.Check(cookie).has_value());
  httplib::Request wrong = Get("/api/faces");
  wrong.set_header("Authorization", "Bearer s3cre");
  EXPECT_TRUE(guard.Check(wrong).has_value());
}

TEST(AccessGuardTest, LoginCookieIsHttpOnlyAndSameSite) {
  const std::string cookie = AccessGuard("s3cret").LoginCookie();
  EXPECT_NE(cookie.find("pmf_console_token=s3cret"), std::string::npos);
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
}

TEST(AccessGuardTest, PostWithoutThePageHeaderIsRefusedEvenWithTheToken) {
  const AccessGuard guard("s3cret");
  httplib::Request form = PagePost("/api/faces/abc/forget");
  form.headers.erase(kPageHeader);
  form.set_header("Cookie", "pmf_console_token=s3cret");
  const std::optional<Refusal> refusal = guard.Check(form);
  ASSERT_TRUE(refusal.has_value());
  EXPECT_EQ(refusal->http_status, 403);
}

TEST(AccessGuardTest, PostFromAnotherOriginIsRefused) {
  const AccessGuard guard("");
  httplib::Request other = PagePost("/api/faces/abc/forget");
  other.set_header("Origin", "http://evil.example");
  EXPECT_EQ(guard.Check(other)->http_status, 403);
  httplib::Request own = PagePost("/api/faces/abc/forget");
  own.set_header("Origin", "http://127.0.0.1:8080");
  EXPECT_FALSE(guard.Check(own).has_value());
}

TEST(AccessGuardTest, LoginNeedsNoTokenButThePageHeader) {
  const AccessGuard guard("s3cret");
  EXPECT_FALSE(guard.Check(PagePost("/api/login")).has_value());
}

}  // namespace
}  // namespace pmf::console
