// pmf-server --listen ADDR --data-dir DIR [--config FILE] [--port-file FILE]
// pmf-server --wipe [--yes] [--data-dir DIR] [--config FILE]
// pmf-server --print-config [--config FILE]
//
// Serves pmf.v1 over gRPC until SIGTERM or SIGINT, then shuts down cleanly:
// health goes NOT_SERVING and calls in flight get a grace period. --wipe
// erases the data dir's biometric files instead (server/data_dir.h) and exits,
// after a y/N question on a terminal; without one it needs --yes.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "pmf/geometry/camera.h"
#include "server/data_dir.h"
#include "server/server.h"
#include "server/server_config.h"

namespace {

// Long enough for a forward pass in flight to finish, short enough for a
// service manager's stop timeout (systemd's default is 90 s, docker's 10 s).
constexpr std::chrono::milliseconds kShutdownGrace(5000);

constexpr char kUsage[] =
    "usage: pmf-server [--listen ADDR] [--data-dir DIR] [--config FILE] [--port-file FILE]\n"
    "       pmf-server --wipe [--yes] [--data-dir DIR] [--config FILE]\n"
    "       pmf-server --print-config [--config FILE]\n"
    "  --listen ADDR     host:port to serve on (default 127.0.0.1:50051; port 0 = any)\n"
    "  --data-dir DIR    learned faces and models (default $XDG_DATA_HOME/pmf or\n"
    "                    $HOME/.local/share/pmf); created when missing\n"
    "  --config FILE     JSON config (keys in docs/configuration.md); default built-in values\n"
    "  --port-file FILE  write the bound port there once serving (for --listen ...:0)\n"
    "  --wipe            erase every learned face and target model in the data dir\n"
    "                    (overwritten, then removed) and exit; refused while a server\n"
    "                    uses the dir. Asks y/N first when stdin is a terminal\n"
    "  --yes             --wipe without asking (needed when stdin is not a terminal)\n"
    "  --print-config    print the effective config (every key, defaults included) as\n"
    "                    a config file on stdout and exit; --config of that output gives\n"
    "                    the same config\n";

struct Flags {
  std::string listen = "127.0.0.1:50051";
  std::filesystem::path data_dir;
  std::optional<std::filesystem::path> config;
  std::optional<std::filesystem::path> port_file;
  bool wipe = false;
  bool yes = false;  // --wipe without the question
  bool print_config = false;
};

std::filesystem::path DefaultDataDir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "pmf";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::filesystem::path(home) / ".local" / "share" / "pmf";
  }
  return std::filesystem::path("/var/lib/pmf");
}

// Accepts "--name value" and "--name=value". Returns nullopt (after printing
// why) on a bad command line.
std::optional<Flags> ParseFlags(int argc, char** argv) {
  Flags flags;
  flags.data_dir = DefaultDataDir();
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (arg == "--wipe") {
      flags.wipe = true;
      continue;
    }
    if (arg == "--yes") {
      flags.yes = true;
      continue;
    }
    if (arg == "--print-config") {
      flags.print_config = true;
      continue;
    }
    std::string name(arg);
    std::optional<std::string> value;
    if (const auto eq = arg.find('='); eq != std::string_view::npos) {
      name = std::string(arg.substr(0, eq));
      value = std::string(arg.substr(eq + 1));
    } else if (i + 1 < argc) {
      value = argv[++i];
    }
    if (!value) {
      std::fprintf(stderr, "pmf-server: %s needs a value\n%s", name.c_str(), kUsage);
      return std::nullopt;
    }
    if (name == "--listen") {
      flags.listen = *value;
    } else if (name == "--data-dir") {
      flags.data_dir = *value;
    } else if (name == "--config") {
      flags.config = *value;
    } else if (name == "--port-file") {
      flags.port_file = *value;
    } else {
      std::fprintf(stderr, "pmf-server: unknown flag %s\n%s", name.c_str(), kUsage);
      return std::nullopt;
    }
  }
  if (flags.yes && !flags.wipe) {
    std::fprintf(stderr, "pmf-server: --yes only applies to --wipe\n");
    return std::nullopt;
  }
  return flags;
}

// Erasing biometric data cannot be undone: on a terminal the user answers
// y/N; a script (no terminal) must say --yes, so a stray --wipe in a service
// file or a copied command line erases nothing.
bool ConfirmWipe(const std::filesystem::path& data_dir, const pmf::server::StoreConfig& store,
                 bool yes) {
  if (yes) return true;
  // A shared store is every robot's memory, not this machine's.
  const std::string where =
      store.shared() ? data_dir.string() + " and the shared store (every server of the fleet)"
                     : data_dir.string();
  if (::isatty(STDIN_FILENO) != 1) {
    std::fprintf(stderr,
                 "pmf-server: --wipe erases every learned face and target model in %s; "
                 "stdin is not a terminal to ask, so add --yes to confirm\n",
                 where.c_str());
    return false;
  }
  std::fprintf(stderr, "Erase every learned face and target model in %s? [y/N] ", where.c_str());
  std::fflush(stderr);
  std::string answer;
  for (int c = std::getchar(); c != EOF && c != '\n'; c = std::getchar()) {
    answer += static_cast<char>(c);
  }
  if (answer == "y" || answer == "Y" || answer == "yes" || answer == "YES" || answer == "Yes") {
    return true;
  }
  std::fprintf(stderr, "pmf-server: not wiped\n");
  return false;
}

// Written to a temporary name and renamed, so a reader never sees half a number.
bool WritePortFile(const std::filesystem::path& path, int port) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << port << "\n";
    if (!out.flush()) return false;
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  return !error;
}

// Self-pipe: the handler only write()s (async-signal-safe), main() blocks in
// read(). Unlike sigwait() with a blocked mask this also works when a library
// started a thread before main() (that thread would not inherit the mask).
int g_stop_pipe[2] = {-1, -1};

extern "C" void OnStopSignal(int signal_number) {
  const int saved_errno = errno;
  const unsigned char byte = static_cast<unsigned char>(signal_number);
  [[maybe_unused]] const ssize_t written = write(g_stop_pipe[1], &byte, 1);
  errno = saved_errno;
}

// Installed before the pipeline loads, so a stop request during the model
// load is not lost: the server stops right after it starts.
bool InstallStopHandlers() {
  if (pipe2(g_stop_pipe, O_CLOEXEC) != 0) return false;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  return sigaction(SIGINT, &action, nullptr) == 0 && sigaction(SIGTERM, &action, nullptr) == 0;
}

int WaitForStopSignal() {
  unsigned char byte = 0;
  while (read(g_stop_pipe[0], &byte, 1) < 0 && errno == EINTR) {
  }
  return byte;
}

// The camera settings distances depend on, one line each, so that a missing
// or wrong calibration profile shows in the log before a wrong distance does:
// every loaded profile (name, file, the image width and field of view it was
// made for), the default one, and the field of view a request without one gets.
void LogCameraConfig(const pmf::server::ServerConfig& config) {
  const pmf::pipeline::PipelineConfig& pipeline = config.pipeline;
  for (const auto& [name, profile] : pipeline.profiles) {
    const auto file = config.calibration_profile_files.find(name);
    spdlog::info(
        "calibration profile \"{}\": {}, made for {} px wide images at {:g} deg", name,
        file == config.calibration_profile_files.end() ? "(no file)" : file->second.string(),
        profile.image_width(), pmf::geometry::RadToDeg(profile.horizontal_fov_rad()));
  }
  if (pipeline.profiles.empty()) spdlog::info("calibration profiles: none loaded");
  if (pipeline.default_profile.empty()) {
    spdlog::info("default calibration profile: none, the average adult (docs/calibration.md)");
  } else {
    spdlog::info("default calibration profile: \"{}\"", pipeline.default_profile);
  }
  spdlog::info("horizontal field of view: {:g} deg (when a request gives none)",
               pipeline.horizontal_fov_deg);
}

// --wipe: 0 when everything was erased (or there was nothing), 1 otherwise.
int Wipe(const pmf::server::ServerOptions& options) {
  if (options.config.store.shared()) {
    const pmf::core::Status wiped = pmf::server::WipeSharedStore(options.config.store);
    if (!wiped.ok()) {
      spdlog::critical("wipe: {}", std::string(wiped.message()));
      return 1;
    }
  }
  auto erased = pmf::server::WipeDataDir(options.data_dir, options.config.gallery);
  if (!erased.ok()) {
    spdlog::critical("wipe: {}", std::string(erased.status().message()));
    return 1;
  }
  for (const std::filesystem::path& file : *erased) spdlog::info("erased {}", file.string());
  spdlog::info("wiped {}: {} erased", options.data_dir.string(),
               erased->size() == 1 ? "1 file" : std::to_string(erased->size()) + " files");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Everything the server writes (the face gallery with its embeddings and
  // thumbnails, SQLite's journal, target models, the port file) is its
  // user's alone: 0600 files, 0700 directories.
  ::umask(0077);
  spdlog::set_default_logger(spdlog::stderr_color_mt("pmf-server"));
  const std::optional<Flags> flags = ParseFlags(argc, argv);
  if (!flags) return 2;

  pmf::server::ServerOptions options;
  options.listen_address = flags->listen;
  options.data_dir = flags->data_dir;
  if (flags->config) {
    auto config = pmf::server::LoadServerConfig(*flags->config);
    if (!config.ok()) {
      spdlog::critical("{}", std::string(config.status().message()));
      return 2;
    }
    options.config = *std::move(config);
  }

  if (flags->print_config) {
    const auto text = pmf::server::PrintServerConfig(options.config);
    if (!text.ok()) {
      spdlog::critical("{}", std::string(text.status().message()));
      return 1;
    }
    std::fputs(text->c_str(), stdout);
    std::fputs("\n", stdout);
    return 0;
  }
  if (flags->wipe)
    return ConfirmWipe(options.data_dir, options.config.store, flags->yes) ? Wipe(options) : 1;

  if (!InstallStopHandlers()) {
    spdlog::critical("cannot install SIGTERM/SIGINT handlers: {}", std::strerror(errno));
    return 1;
  }
  auto server = pmf::server::Server::Start(options);
  if (!server.ok()) {
    spdlog::critical("cannot start: {}", std::string(server.status().message()));
    return 1;
  }
  spdlog::info("serving pmf.v1 on port {} (listen {}), data dir {}", (*server)->port(),
               options.listen_address, options.data_dir.string());
  LogCameraConfig(options.config);
  if (flags->port_file && !WritePortFile(*flags->port_file, (*server)->port())) {
    spdlog::critical("cannot write the port file {}", flags->port_file->string());
    return 1;
  }
  const std::filesystem::path& metrics_port_file = options.config.metrics.port_file;
  if (!metrics_port_file.empty() && !WritePortFile(metrics_port_file, (*server)->metrics_port())) {
    spdlog::critical("cannot write the metrics port file {}", metrics_port_file.string());
    return 1;
  }

  const int signal_number = WaitForStopSignal();
  spdlog::info("{} received, shutting down (grace {} ms)", strsignal(signal_number),
               kShutdownGrace.count());
  (*server)->Shutdown(kShutdownGrace);
  spdlog::info("stopped");
  return 0;
}
