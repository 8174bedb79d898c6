// pmf-console's HTTP side over a real socket (httplib client and server),
// its gRPC side pointed at a port nobody listens on: access checks, error
// statuses and the pages, without a pmf-server. The browser test
// (console_browser_test.cc) covers the calls that reach a real server.
#include "console_api.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "client_rpc.h"

namespace pmf::console {
namespace {

// Nothing listens on port 1 of loopback: every call fails at once, UNAVAILABLE.
constexpr char kNoServer[] = "127.0.0.1:1";

class ConsoleApiTest : public ::testing::Test {
 protected:
  void Start(const std::string& token) {
    guard_ = std::make_unique<AccessGuard>(token);
    api_ = std::make_unique<ConsoleApi>(client::MakeChannel(kNoServer),
                                        ConsoleApiOptions{.server = kNoServer, .timeout_s = 5},
                                        *guard_, streams_, nullptr);
    api_->Register(http_);
    port_ = http_.bind_to_any_port("127.0.0.1");
    ASSERT_GT(port_, 0);
    thread_ = std::thread([this] { http_.listen_after_bind(); });
    while (!http_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  void TearDown() override {
    http_.stop();
    if (thread_.joinable()) thread_.join();
  }
  httplib::Client Client() const { return httplib::Client("127.0.0.1", port_); }
  // The headers a console page's POST carries.
  httplib::Headers PageHeaders() const { return {{kPageHeader, "1"}}; }

  WatchedStreams streams_;
  std::unique_ptr<AccessGuard> guard_;
  std::unique_ptr<ConsoleApi> api_;
  httplib::Server http_;
  std::thread thread_;
  int port_ = 0;
};

TEST_F(ConsoleApiTest, ServesTheEmbeddedPages) {
  Start("");
  const httplib::Result index = Client().Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_NE(index->body.find("pmf console"), std::string::npos);
  EXPECT_EQ(Client().Get("/console.js")->get_header_value("Content-Type"),
            "text/javascript; charset=utf-8");
  EXPECT_EQ(Client().Get("/nothing.html")->status, 404);
  EXPECT_EQ(Client().Get("/api/nothing")->status, 404);
}

TEST_F(ConsoleApiTest, AnUnreachableServerIsA503WithItsAddress) {
  Start("");
  const httplib::Result faces = Client().Get("/api/faces");
  ASSERT_TRUE(faces);
  EXPECT_EQ(faces->status, 503);
  EXPECT_NE(faces->body.find("cannot reach pmf-server at 127.0.0.1:1"), std::string::npos)
      << faces->body;
}

TEST_F(ConsoleApiTest, AStreamNeverWatchedIs404) {
  Start("");
  const httplib::Result frame = Client().Get("/api/streams/cam-9/frame");
  EXPECT_EQ(frame->status, 404);
  EXPECT_NE(frame->body.find("no watched frame of stream cam-9"), std::string::npos);
}

TEST_F(ConsoleApiTest, AFrameOnceWatchedIsServedWithItsPeople) {
  pmf::v1::WatchedFrame frame;
  frame.set_stream_id("cam-1");
  frame.set_frame_number(7);
  frame.set_jpeg("\xff\xd8 not really a jpeg");
  frame.mutable_analysis()->add_people()->set_track_id("0f3a");
  streams_.Record(frame);
  Start("");
  const httplib::Result people = Client().Get("/api/streams/cam-1/people");
  ASSERT_EQ(people->status, 200);
  EXPECT_NE(people->body.find("\"track_id\":\"0f3a\""), std::string::npos) << people->body;
  EXPECT_NE(people->body.find("\"jpeg\":\"\""), std::string::npos) << "people carry no image";
  EXPECT_EQ(Client().Get("/api/streams/cam-1/frame.jpg")->body, frame.jpeg());
}

TEST_F(ConsoleApiTest, WithATokenEveryPageAndCallIs401UntilLogin) {
  Start("s3cret");
  const httplib::Result page = Client().Get("/");
  EXPECT_EQ(page->status, 401);
  EXPECT_NE(page->body.find("login-form"), std::string::npos) << "the login page stands in";
  EXPECT_EQ(Client().Get("/console.js")->status, 401);
  EXPECT_EQ(Client().Get("/api/status")->status, 401);
  EXPECT_EQ(
      Client()
          .Post("/api/login", PageHeaders(), "token=wrong", "application/x-www-form-urlencoded")
          ->status,
      401);

  const httplib::Result login = Client().Post("/api/login", PageHeaders(), "token=s3cret",
                                              "application/x-www-form-urlencoded");
  ASSERT_EQ(login->status, 200);
  const std::string cookie = login->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  const std::string value = cookie.substr(0, cookie.find(';'));
  EXPECT_EQ(Client().Get("/api/status", {{"Cookie", value}})->status, 200);
  EXPECT_EQ(Client().Get("/api/status", {{"Authorization", "Bearer s3cret"}})->status, 200);
}

TEST_F(ConsoleApiTest, ChangesNeedThePageHeaderAndASmallJsonBody) {
  Start("");
  EXPECT_EQ(Client().Post("/api/faces/abc/forget")->status, 403) << "a cross-site form";
  EXPECT_EQ(Client().Get("/api/faces/abc/forget")->status, 404) << "changes are POST only";
  EXPECT_EQ(
      Client().Post("/api/faces/abc/rename", PageHeaders(), "{name", "application/json")->status,
      400);
  const std::string huge(1 << 20, 'x');
  EXPECT_EQ(Client().Post("/api/faces/abc/rename", PageHeaders(), huge, "application/json")->status,
            413);
  const std::string long_id(300, 'a');
  EXPECT_EQ(Client().Post("/api/faces/" + long_id + "/forget", PageHeaders())->status, 400);
  EXPECT_EQ(Client().Get("/api/status")->status, 200) << "the console keeps serving";
}

}  // namespace
}  // namespace pmf::console
