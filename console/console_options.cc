#include "console_options.h"

#include <cstdlib>
#include <utility>

#include "cli_args.h"

namespace pmf::console {
namespace {

std::optional<double> PositiveNumber(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(value > 0)) return std::nullopt;
  return value;
}

}  // namespace

std::optional<core::HostPort> SplitListen(const std::string& listen) {
  core::StatusOr<core::HostPort> parts = core::SplitListenAddress(listen);
  if (!parts.ok() || parts->host.empty()) return std::nullopt;
  return *std::move(parts);
}

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::optional<std::string> ParseConsoleOptions(const std::vector<std::string>& args,
                                               ConsoleOptions& options) {
  const int count = static_cast<int>(args.size());
  for (int i = 0; i < count; ++i) {
    const client::CliArg arg = client::SplitArg(args[i]);
    std::string text;
    const auto value = [&](std::string& out) {
      return client::TakeValue(args, count, &i, arg, out);
    };
    if (arg.name == "--help" || arg.name == "-h") {
      options.help = true;
    } else if (arg.name == "--listen") {
      if (!value(options.listen) || !SplitListen(options.listen)) return "--listen needs HOST:PORT";
    } else if (arg.name == "--server") {
      if (!value(options.server) || options.server.empty()) return "--server needs an address";
    } else if (arg.name == "--token-file") {
      if (!value(options.token_file) || options.token_file.empty())
        return "--token-file needs a file";
    } else if (arg.name == "--port-file") {
      if (!value(options.port_file) || options.port_file.empty()) return "--port-file needs a file";
    } else if (arg.name == "--timeout") {
      const bool ok = value(text) && PositiveNumber(text);
      if (!ok) return "--timeout needs a positive number of seconds";
      options.timeout_s = *PositiveNumber(text);
    } else if (arg.name == "--watch-fps") {
      const bool ok = value(text) && PositiveNumber(text);
      if (!ok) return "--watch-fps needs a positive number of frames per second";
      options.watch_fps = *PositiveNumber(text);
    } else if (arg.name == "--image-width") {
      const bool ok = value(text) && PositiveNumber(text) && *PositiveNumber(text) <= 4096;
      if (!ok) return "--image-width needs a width in pixels, 1-4096";
      options.image_width = static_cast<int>(*PositiveNumber(text));
    } else {
      return "unknown argument: " + args[i];
    }
  }
  const std::optional<core::HostPort> listen = SplitListen(options.listen);
  if (!IsLoopback(listen->host) && options.token_file.empty()) {
    return "--listen " + options.listen +
           " is not a loopback address: give --token-file so browsers need the token";
  }
  return std::nullopt;
}

std::string ConsoleUsage() {
  return "usage: pmf-console [--listen HOST:PORT] [--server ADDR] [--token-file FILE]\n"
         "                   [--port-file FILE] [--timeout SECONDS] [--watch-fps FPS]\n"
         "                   [--image-width PX]\n"
         "  The operator console (docs/console.md): pages at http://HOST:PORT/ showing\n"
         "  what pmf-server sees (WatchStreams), its tracks, face gallery and targets.\n"
         "  --listen HOST:PORT  where the pages are served (default 127.0.0.1:8080);\n"
         "                      beyond loopback only with --token-file\n"
         "  --server ADDR       pmf-server or the fleet's balancer (default 127.0.0.1:50051)\n"
         "  --token-file FILE   the token sent to pmf-server (as PMF_TOKEN_FILE) and asked\n"
         "                      of every browser (a login page)\n"
         "  --port-file FILE    write the bound port there once serving (for port 0)\n"
         "  --timeout SECONDS   deadline of each call a page makes (default 10)\n"
         "  --watch-fps FPS     frames a second asked per stream (default 4; the server caps)\n"
         "  --image-width PX    width of the watched frames (default 640; the server caps)\n"
         "  PMF_TLS_CA_FILE     as for pmf: a TLS channel trusting that CA\n";
}

}  // namespace pmf::console
