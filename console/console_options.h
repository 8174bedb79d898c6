// pmf-console's command line (docs/console.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pmf/core/host_port.h"

namespace pmf::console {

struct ConsoleOptions {
  std::string listen = "127.0.0.1:8080";   // HOST:PORT of the pages; port 0 = any free one
  std::string server = "127.0.0.1:50051";  // pmf-server or the fleet's load balancer
  // A file holding the token: sent to pmf-server as the CLI's PMF_TOKEN_FILE
  // is, and asked of every browser. Empty = none (loopback only).
  std::string token_file;
  std::string port_file;    // where the bound port is written once serving
  double timeout_s = 10.0;  // [s] deadline of each call a page makes
  // [frames/s] per stream asked of WatchStreams; the server's watch.max_fps
  // caps it. 4 is "a few fps" for a person watching, a tenth of a stream's
  // 30-40 fps (docs/speed.md).
  double watch_fps = 4.0;
  // [px] width of the watched JPEGs; the server's watch.image_width caps it.
  int image_width = 640;
  bool help = false;
};

// "HOST:PORT" or "[V6]:PORT" -> its parts (core::SplitListenAddress);
// nullopt unless PORT is 0-65535, and for ":PORT": the console names the
// interface it listens on.
std::optional<core::HostPort> SplitListen(const std::string& listen);
// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopback(const std::string& host);

// Fills `options` from the arguments after the program name; returns the
// error message of a bad command line. Listening beyond loopback needs
// --token-file: otherwise anyone who reaches the port could forget faces.
std::optional<std::string> ParseConsoleOptions(const std::vector<std::string>& args,
                                               ConsoleOptions& options);

std::string ConsoleUsage();

}  // namespace pmf::console
