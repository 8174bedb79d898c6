// N concurrent streams on servers of the same binary in several threading
// configurations, measured in one run, one configuration after the other:
// does the default give N streams at least 90 % of the best total this
// machine gives for the work in any configuration (issue 23, point 3)?
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pmf::bench {

struct ThreadingComparisonOptions {
  std::string server_binary;
  // The default configuration's --config (empty = the built-in defaults);
  // the other configurations are written on their own, without it.
  std::string server_config;
  std::filesystem::path scratch;   // data dirs and config files go here
  std::vector<int> stream_counts;  // e.g. {2, 4}
  int rounds = 2;                  // every configuration once per round
};

// Prints one row per configuration and stream count (total fps, the mean of
// the rounds) and "ratio default / best" per stream count; false when a server
// or a stream failed.
bool PrintThreadingComparison(const ThreadingComparisonOptions& options,
                              const std::vector<std::string>& frames);

}  // namespace pmf::bench
