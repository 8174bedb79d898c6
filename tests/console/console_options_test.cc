#include "console_options.h"

#include <gtest/gtest.h>

namespace pmf::console {
namespace {

TEST(ConsoleOptionsTest, DefaultsListenOnLoopbackAndWatchTheLocalServer) {
  ConsoleOptions options;
  EXPECT_FALSE(ParseConsoleOptions({}, options).has_value());
  EXPECT_EQ(options.listen, "127.0.0.1:8080");
  EXPECT_EQ(options.server, "127.0.0.1:50051");
  EXPECT_TRUE(options.token_file.empty());
}

TEST(ConsoleOptionsTest, ReadsEveryOption) {
  ConsoleOptions options;
  EXPECT_FALSE(
      ParseConsoleOptions({"--listen=127.0.0.1:0", "--server", "lb:443", "--token-file", "/t",
                           "--port-file=/p", "--timeout=3", "--watch-fps=2", "--image-width=320"},
                          options)
          .has_value());
  EXPECT_EQ(options.listen, "127.0.0.1:0");
  EXPECT_EQ(options.server, "lb:443");
  EXPECT_EQ(options.token_file, "/t");
  EXPECT_EQ(options.port_file, "/p");
  EXPECT_DOUBLE_EQ(options.timeout_s, 3.0);
  EXPECT_DOUBLE_EQ(options.watch_fps, 2.0);
  EXPECT_EQ(options.image_width, 320);
}

TEST(ConsoleOptionsTest, BeyondLoopbackNeedsAToken) {
  ConsoleOptions open;
  const std::optional<std::string> error = ParseConsoleOptions({"--listen=0.0.0.0:8080"}, open);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("--token-file"), std::string::npos);
  ConsoleOptions guarded;
  EXPECT_FALSE(
      ParseConsoleOptions({"--listen=0.0.0.0:8080", "--token-file=/t"}, guarded).has_value());
}

TEST(ConsoleOptionsTest, BadValuesAreNamed) {
  ConsoleOptions options;
  EXPECT_EQ(*ParseConsoleOptions({"--listen=nowhere"}, options), "--listen needs HOST:PORT");
  EXPECT_EQ(*ParseConsoleOptions({"--timeout=-1"}, options),
            "--timeout needs a positive number of seconds");
  EXPECT_EQ(*ParseConsoleOptions({"--bogus"}, options), "unknown argument: --bogus");
  EXPECT_EQ(*ParseConsoleOptions({"--server"}, options), "--server needs an address");
}

TEST(ConsoleOptionsTest, SplitsListenAddresses) {
  EXPECT_EQ(SplitListen("127.0.0.1:8080")->port, 8080);
  EXPECT_EQ(SplitListen("[::1]:0")->host, "::1");
  EXPECT_FALSE(SplitListen("127.0.0.1:70000").has_value());
  EXPECT_TRUE(IsLoopback("127.0.0.1"));
  EXPECT_TRUE(IsLoopback("localhost"));
  EXPECT_FALSE(IsLoopback("0.0.0.0"));
}

}  // namespace
}  // namespace pmf::console
