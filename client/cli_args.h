// Command-line option spelling shared by the pmf subcommands.
#pragma once

#include <optional>
#include <string>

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

}  // namespace pmf::client
