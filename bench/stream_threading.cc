#include "stream_threading.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include "stream_client.h"

namespace pmf::bench {
namespace {

struct ThreadingConfig {
  const char* name;
  const char* json;  // nullptr = the default configuration
};

// The default, and the ways a robot team could lay the work on the cores
// instead: every pose pass on one core (a frame per core), and that with the
// face embeddings on one thread too (nothing of a frame spreads).
constexpr ThreadingConfig kConfigs[] = {
    {"default", nullptr},
    {"pose.num_threads 1", R"({"pose": {"num_threads": 1}})"},
    {"pose.num_threads 1, faces.embedding_workers 1",
     R"({"pose": {"num_threads": 1}, "faces": {"embedding_workers": 1}})"},
};

std::string ConfigFile(const ThreadingComparisonOptions& options, const ThreadingConfig& config,
                       int index) {
  if (config.json == nullptr) return options.server_config;
  const std::filesystem::path path =
      options.scratch / ("threading" + std::to_string(index) + ".json");
  std::ofstream(path) << config.json << "\n";
  return path.string();
}

}  // namespace

bool PrintThreadingComparison(const ThreadingComparisonOptions& options,
                              const std::vector<std::string>& frames) {
  constexpr int kConfigCount = static_cast<int>(std::size(kConfigs));
  std::vector<std::unique_ptr<ServerProcess>> servers;
  for (int c = 0; c < kConfigCount; ++c) {
    servers.push_back(
        ServerProcess::Start(options.server_binary, ConfigFile(options, kConfigs[c], c),
                             options.scratch / ("threading-server" + std::to_string(c))));
    if (servers.back() == nullptr) {
      std::fprintf(stderr, "pmf-bench: the \"%s\" server did not reach SERVING\n",
                   kConfigs[c].name);
      return false;
    }
  }
  // total[count][config]: the sum of the rounds' fps. Rounds go over every
  // configuration in turn, so a change of load hits them all alike.
  std::map<int, std::vector<double>> total;
  for (int round = 0; round < options.rounds; ++round) {
    for (const int count : options.stream_counts) {
      total[count].resize(kConfigCount, 0.0);
      for (int c = 0; c < kConfigCount; ++c) {
        const auto fps = ConcurrentFps(*servers[c], frames, count, /*recompute_all=*/false,
                                       "threading-r" + std::to_string(round));
        if (!fps) {
          std::fprintf(stderr, "pmf-bench: %d streams on \"%s\" failed\n", count, kConfigs[c].name);
          return false;
        }
        total[count][c] += *fps;
      }
    }
  }
  std::printf(
      "threading: concurrent streams of %zu vtest frames each, fast mode, total fps (mean "
      "of %d rounds), one server per configuration\n",
      frames.size(), options.rounds);
  for (const int count : options.stream_counts) {
    std::vector<double>& fps = total[count];
    for (double& sum : fps) sum /= options.rounds;
    for (int c = 0; c < kConfigCount; ++c) {
      std::printf("  %d streams, %-48s %6.1f fps\n", count, kConfigs[c].name, fps[c]);
    }
    const double best = *std::max_element(fps.begin(), fps.end());
    std::printf(
        "ratio %d streams default / best configuration (total fps): %.2f (target >= 0.90)\n", count,
        fps[0] / best);
  }
  return true;
}

}  // namespace pmf::bench
