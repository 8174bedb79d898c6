// pmf-server's metrics endpoint and its config, without models: the HTTP
// side (what is served, 404s, a taken port, shutdown) and metrics.* parsing.
#include "server/metrics_endpoint.h"

#include <atomic>
#include <string>

#include <gtest/gtest.h>

#include "server/server_config.h"

// After every header that reaches Eigen: httplib.h brings <resolv.h>, whose
// `_res` macro breaks Eigen's parameters of that name.
#include <httplib.h>

namespace pmf::server {
namespace {

TEST(MetricsConfigTest, OffByDefaultAndParsedFromTheConfigFile) {
  EXPECT_FALSE(ServerConfig{}.metrics.enabled());
  const auto config = ParseServerConfig(
      R"({"metrics": {"listen": "127.0.0.1:9464", "port_file": "m.port"}})", "/etc/pmf");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->metrics.listen, "127.0.0.1:9464");
  EXPECT_EQ(config->metrics.port_file, "/etc/pmf/m.port") << "relative to the config file";
}

TEST(MetricsConfigTest, PrintConfigRoundTripsBothKeys) {
  ServerConfig config;
  config.metrics.listen = "[::1]:0";
  config.metrics.port_file = "/run/pmf/metrics.port";
  const auto printed = PrintServerConfig(config);
  ASSERT_TRUE(printed.ok()) << printed.status();
  EXPECT_NE(printed->find("\"listen\": \"[::1]:0\""), std::string::npos) << *printed;
  const auto parsed = ParseServerConfig(*printed);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->metrics.listen, "[::1]:0");
  EXPECT_EQ(parsed->metrics.port_file, "/run/pmf/metrics.port");
}

TEST(MetricsConfigTest, BadAddressesAndAPortFileWithoutListenAreRefused) {
  const auto no_port = ParseServerConfig(R"({"metrics": {"listen": "localhost"}})");
  EXPECT_EQ(no_port.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(no_port.status().message().find("metrics.listen"), std::string::npos)
      << no_port.status();
  const auto big_port = ParseServerConfig(R"({"metrics": {"listen": "127.0.0.1:70000"}})");
  EXPECT_EQ(big_port.status().code(), absl::StatusCode::kInvalidArgument);
  const auto orphan = ParseServerConfig(R"({"metrics": {"port_file": "m.port"}})");
  EXPECT_EQ(orphan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(orphan.status().message().find("metrics.port_file"), std::string::npos)
      << orphan.status();
}

TEST(MetricsEndpointTest, ServesTheTextOnGetMetricsAndNothingElse) {
  std::atomic<int> renders{0};
  auto endpoint = MetricsEndpoint::Start("127.0.0.1:0", [&] {
    ++renders;
    return std::string("# TYPE pmf_x gauge\npmf_x 1\n");
  });
  ASSERT_TRUE(endpoint.ok()) << endpoint.status();
  ASSERT_GT((*endpoint)->port(), 0);
  httplib::Client client("127.0.0.1", (*endpoint)->port());
  const auto scrape = client.Get("/metrics");
  ASSERT_TRUE(scrape) << httplib::to_string(scrape.error());
  EXPECT_EQ(scrape->status, 200);
  EXPECT_EQ(scrape->body, "# TYPE pmf_x gauge\npmf_x 1\n");
  EXPECT_EQ(scrape->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_EQ(renders, 1);
  const auto other_path = client.Get("/");
  ASSERT_TRUE(other_path);
  EXPECT_EQ(other_path->status, 404);
  const auto post = client.Post("/metrics", "x", "text/plain");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 404);
  EXPECT_EQ(renders, 1) << "only GET /metrics renders";
}

TEST(MetricsEndpointTest, APortInUseIsUnavailableNamingTheSetting) {
  auto first = MetricsEndpoint::Start("127.0.0.1:0", [] { return std::string(); });
  ASSERT_TRUE(first.ok()) << first.status();
  const std::string taken = "127.0.0.1:" + std::to_string((*first)->port());
  auto second = MetricsEndpoint::Start(taken, [] { return std::string(); });
  ASSERT_FALSE(second.ok()) << "a second endpoint must not share the port";
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find("metrics.listen"), std::string::npos) << second.status();
}

TEST(MetricsEndpointTest, StopsListeningWhenDestroyed) {
  auto endpoint = MetricsEndpoint::Start("127.0.0.1:0", [] { return std::string("pmf_x 1\n"); });
  ASSERT_TRUE(endpoint.ok()) << endpoint.status();
  const int port = (*endpoint)->port();
  endpoint->reset();  // joins its threads; a hang here fails by timeout
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(1);
  EXPECT_FALSE(client.Get("/metrics")) << "nothing listens on " << port << " any more";
}

}  // namespace
}  // namespace pmf::server
