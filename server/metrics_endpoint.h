// pmf-server's Prometheus endpoint (docs/metrics.md): GET /metrics on a port
// of its own, served by Debian's cpp-httplib on threads of its own, so a
// scrape never takes a gRPC thread and a slow scraper only delays scrapes.
// Anything but GET /metrics is 404.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "pmf/core/status.h"

namespace httplib {
class Server;
}

namespace pmf::server {

struct MetricsConfig {
  // host:port of the endpoint, e.g. "127.0.0.1:9464" (the port
  // OpenTelemetry's Prometheus exporter uses); empty = no endpoint, the
  // default. Port 0 = any free port (Server::metrics_port()). Loopback
  // unless the scraper is on another machine: the numbers tell how busy the
  // robot is and how many people it tracks, to anyone who can connect.
  std::string listen;
  // The bound port is written there once the server serves (as pmf-server's
  // --port-file does for gRPC); empty = none. Relative to the config file.
  std::filesystem::path port_file;

  bool enabled() const { return !listen.empty(); }
  // Its keys in pmf-server's config file, under "metrics".
  template <class Fields>
  void VisitFields(Fields& f) {
    f("listen", listen);
    f("port_file", port_file);
  }
  // INVALID_ARGUMENT for a listen address that is not host:port, or a
  // port_file without listen.
  core::Status Validate() const;
};

class MetricsEndpoint {
 public:
  // Binds `listen` (MetricsConfig::listen) and serves `render()`'s text as
  // text/plain; version=0.0.4 on GET /metrics. UNAVAILABLE naming the
  // address when it cannot be bound (in use: no SO_REUSEPORT, unlike
  // httplib's default, so a second server cannot share the port);
  // INVALID_ARGUMENT for a malformed address. `render` runs on the
  // endpoint's thread and must be thread-safe.
  static core::StatusOr<std::unique_ptr<MetricsEndpoint>> Start(
      std::string_view listen, std::function<std::string()> render);
  // Stops listening and joins its threads.
  ~MetricsEndpoint();
  MetricsEndpoint(const MetricsEndpoint&) = delete;
  MetricsEndpoint& operator=(const MetricsEndpoint&) = delete;

  int port() const { return port_; }

 private:
  MetricsEndpoint(std::unique_ptr<httplib::Server> http, int port);

  std::unique_ptr<httplib::Server> http_;
  int port_;
  std::atomic<bool> listener_ended_{false};  // listen_after_bind returned
  std::thread listener_;
};

}  // namespace pmf::server
