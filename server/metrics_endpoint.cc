#include "server/metrics_endpoint.h"

#include <sys/socket.h>

#include <chrono>
#include <utility>

#include <httplib.h>

#include "absl/strings/str_cat.h"
#include "pmf/metrics/text_format.h"
#include "server/listen_port.h"

namespace pmf::server {
namespace {

// Two workers: one scraper on a kept-alive connection does not hold up a
// second one (a person's curl beside Prometheus). Scrapes are rare (every
// 15 s is Prometheus' default) and each renders in well under a millisecond.
constexpr std::size_t kWorkers = 2;
// [s] A kept-alive connection idle this long is closed, freeing its worker.
constexpr time_t kKeepAliveSeconds = 2;
// [s] A client that sends or reads slower than this is dropped.
constexpr time_t kIoTimeoutSeconds = 5;
// [bytes] GET /metrics has no body; anything more is refused unread.
constexpr std::size_t kMaxRequestBodyBytes = 1024;
// How long Start waits for the listener thread to accept.
constexpr auto kStartTimeout = std::chrono::seconds(5);

// As the gRPC port (listen_port.h): SO_REUSEADDR for TIME_WAIT, but not
// httplib's default SO_REUSEPORT, with which a second server would bind the
// same port and take half of the scrapes.
void ExclusiveSocketOptions(socket_t sock) {
  const int on = 1;
  ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
}

}  // namespace

core::Status MetricsConfig::Validate() const {
  if (!listen.empty()) {
    if (const auto address = SplitListenAddress(listen); !address.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("metrics.listen: ", address.status().message(),
                                                     " (e.g. \"127.0.0.1:9464\")"));
    }
  } else if (!port_file.empty()) {
    return absl::InvalidArgumentError(
        "metrics.port_file is set but metrics.listen is empty (the endpoint is off)");
  }
  return absl::OkStatus();
}

core::StatusOr<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::Start(
    std::string_view listen, std::function<std::string()> render) {
  PMF_ASSIGN_OR_RETURN(const HostPort address, SplitListenAddress(listen));
  auto http = std::make_unique<httplib::Server>();
  http->set_socket_options(ExclusiveSocketOptions);
  http->new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  http->set_keep_alive_timeout(kKeepAliveSeconds);
  http->set_read_timeout(kIoTimeoutSeconds);
  http->set_write_timeout(kIoTimeoutSeconds);
  http->set_payload_max_length(kMaxRequestBodyBytes);
  http->Get("/metrics",
            [render = std::move(render)](const httplib::Request&, httplib::Response& response) {
              response.set_content(render(), metrics::kTextFormatContentType);
            });
  // httplib answers 404 to every other path and method by itself.
  http->set_exception_handler(
      [](const httplib::Request&, httplib::Response& response, std::exception_ptr) {
        response.status = 500;
        response.set_content("pmf-server could not render its metrics\n", "text/plain");
      });

  // What httplib binds: "" would be no address at all.
  const std::string host = address.host.empty() ? "0.0.0.0" : address.host;
  int port = address.port;
  if (port == 0) {
    port = http->bind_to_any_port(host);
  } else if (!http->bind_to_port(host, port)) {
    port = -1;
  }
  if (port <= 0) {
    return absl::UnavailableError(absl::StrCat(
        "cannot serve metrics on ", std::string(listen),
        " (metrics.listen): in use by another process, or not an address of this machine"));
  }
  return std::unique_ptr<MetricsEndpoint>(new MetricsEndpoint(std::move(http), port));
}

MetricsEndpoint::MetricsEndpoint(std::unique_ptr<httplib::Server> http, int port)
    : http_(std::move(http)), port_(port) {
  listener_ = std::thread([this] {
    http_->listen_after_bind();
    listener_ended_ = true;
  });
  // httplib's stop() does nothing until its accept loop runs: wait for it, so
  // that a server shut down right after starting still stops this thread.
  // Connections meanwhile wait in the bound socket's backlog.
  const auto give_up = std::chrono::steady_clock::now() + kStartTimeout;
  while (!http_->is_running() && !listener_ended_ && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

MetricsEndpoint::~MetricsEndpoint() {
  http_->stop();
  if (listener_.joinable()) listener_.join();
}

}  // namespace pmf::server
