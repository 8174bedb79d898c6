// pmf-console [--listen HOST:PORT] [--server ADDR] [--token-file FILE] ...
// The operator console of issue 24 (docs/console.md): serves the pages and
// their JSON API, watches every stream of the server on a thread of its own.
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <httplib.h>
#include <spdlog/spdlog.h>

#include "absl/strings/ascii.h"
#include "access_guard.h"
#include "client_rpc.h"
#include "console_api.h"
#include "console_options.h"
#include "stream_watcher.h"
#include "watched_streams.h"

namespace {

httplib::Server* g_http = nullptr;

void StopServing(int) {
  if (g_http != nullptr) g_http->stop();
}

// The browser's token: the file's text without surrounding whitespace, as
// client_rpc.cc sends it to pmf-server. Exits on an unreadable or empty file.
std::string ReadToken(const std::string& path) {
  if (path.empty()) return "";
  std::string error;
  const std::optional<std::string> text = pmf::client::ReadFile(path, error);
  const std::string token = text ? std::string(absl::StripAsciiWhitespace(*text)) : "";
  if (token.empty()) {
    std::cerr << "pmf-console: --token-file " << path << ": " << (text ? "empty" : error) << "\n";
    std::exit(pmf::client::kExitUsage);
  }
  return token;
}

int Serve(const pmf::console::ConsoleOptions& options) {
  const std::string token = ReadToken(options.token_file);
  // The same channel as the CLI's: MakeChannel reads PMF_TOKEN_FILE (and
  // PMF_TLS_CA_FILE), so --token-file is sent to pmf-server as `pmf` sends it.
  if (!options.token_file.empty()) setenv("PMF_TOKEN_FILE", options.token_file.c_str(), 1);
  const std::shared_ptr<grpc::Channel> channel = pmf::client::MakeChannel(options.server);

  pmf::console::WatchedStreams streams;
  pmf::console::StreamWatcher watcher(
      channel,
      {.server = options.server, .max_fps = options.watch_fps, .image_width = options.image_width},
      streams);
  const pmf::console::AccessGuard guard(token);
  pmf::console::ConsoleApi api(channel, {.server = options.server, .timeout_s = options.timeout_s},
                               guard, streams, &watcher);
  httplib::Server http;
  api.Register(http);

  const pmf::core::HostPort listen = *pmf::console::SplitListen(options.listen);
  const int port = listen.port == 0
                       ? http.bind_to_any_port(listen.host)
                       : (http.bind_to_port(listen.host, listen.port) ? listen.port : -1);
  if (port <= 0) {
    std::cerr << "pmf-console: cannot listen on " << options.listen << "\n";
    return pmf::client::kExitFailure;
  }
  if (!options.port_file.empty()) std::ofstream(options.port_file) << port << "\n";
  g_http = &http;
  std::signal(SIGINT, StopServing);
  std::signal(SIGTERM, StopServing);
  spdlog::info("pmf-console: http://{}:{}/ watching pmf-server at {}{}", listen.host, port,
               options.server, token.empty() ? "" : " (token required)");
  http.listen_after_bind();
  g_http = nullptr;
  spdlog::info("pmf-console: stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  pmf::console::ConsoleOptions options;
  if (const std::optional<std::string> error = pmf::console::ParseConsoleOptions(args, options)) {
    std::cerr << "pmf-console: " << *error << " (see pmf-console --help)\n";
    return pmf::client::kExitUsage;
  }
  if (options.help) {
    std::cout << pmf::console::ConsoleUsage();
    return 0;
  }
  return Serve(options);
}
