// Command-line option spelling shared by the pmf subcommands.
#pragma once

#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace pmf::client {

struct CliArg {
  std::string name;                         // "--server"
  std::optional<std::string> inline_value;  // "x" of "--server=x"; nullopt without "="
};

// "--key=value" -> {"--key", "value"}; anything else -> {arg, nullopt}.
inline CliArg SplitArg(const std::string& arg) {
  const auto equals = arg.find('=');
  if (arg.rfind("--", 0) != 0 || equals == std::string::npos) return {arg, std::nullopt};
  return {arg.substr(0, equals), arg.substr(equals + 1)};
}

// The value of option args[*i]: its "=value", else the next argument (then
// *i moves past it). False when there is none.
template <typename Args>
bool TakeValue(const Args& args, int count, int* i, const CliArg& arg, std::string& out) {
  if (arg.inline_value) {
    out = *arg.inline_value;
    return true;
  }
  if (*i + 1 >= count) return false;
  out = args[++*i];
  return true;
}

// True when any argument after the subcommand is --help or -h: every
// subcommand answers it with its usage on stdout, whatever else was typed.
inline bool WantsHelp(int argc, char** argv) {
  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") return true;
  }
  return false;
}

// "1 embedding", "3 embeddings": `plural` when it is not singular + "s".
inline std::string Counted(long count, std::string_view singular, std::string_view plural = {}) {
  std::string word(count == 1 ? singular : plural.empty() ? singular : plural);
  if (count != 1 && plural.empty()) word += "s";
  return std::to_string(count) + " " + word;
}

// Where every networked subcommand connects, and how long it waits.
struct ConnectionOptions {
  std::string server = "127.0.0.1:50051";
  double timeout_s = 30.0;  // [s] deadline of each call
};

// --server ADDR and --timeout SECONDS. nullopt when `arg` is neither; else
// "" when parsed, or the error message. `value` is TakeValue bound to the
// argument list.
template <typename Value>
std::optional<std::string> ParseConnectionOption(const std::string& arg, Value&& value,
                                                 ConnectionOptions& options) {
  std::string text;
  if (arg == "--server") {
    if (!value(options.server) || options.server.empty()) return "--server needs an address";
    return "";
  }
  if (arg != "--timeout") return std::nullopt;
  if (!value(text)) return "--timeout needs a number of seconds";
  char* end = nullptr;
  options.timeout_s = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(options.timeout_s > 0)) {
    return "--timeout needs a positive number of seconds, got '" + text + "'";
  }
  return "";
}

}  // namespace pmf::client
