// How many pieces of work this process runs side by side at this moment,
// each wanting a core of its own: the frames its pipelines analyse (a
// pipeline's Analyze counts one per frame) and the network passes a frame
// runs in parallel (MoveNetDetector::DetectEach counts one per extra thread).
// A network reads it before each inference to choose its threads
// (XnnpackGraph::Invoke).
//
// Why: with one piece of work, a network's thread pool spreads each layer
// over both cores (MoveNet 7.1 ms on 2 threads against 11.2 ms on one, this
// 2-core machine, 2026-12-25). With two or more, their pools want the same
// cores: each of MoveNet's ~100 per-layer joins then waits for a worker that
// another piece holds (`pmf-bench --serving` at commit 34b1588, AMD EPYC,
// 2 cores, load ~4: 4 concurrent vtest streams 13.7 fps in all against 32.8
// for two). A network on its caller thread alone has no joins, and two such
// runs keep both cores busy. PoolOrCaller's timings would find that out too,
// but only after probes that each cost a slow inference; this count knows it
// before the first one.
#pragma once

#include <atomic>

namespace pmf::nn {

class ConcurrentWork {
 public:
  // Counts one piece of work for its lifetime.
  class Scope {
   public:
    Scope() { running_.fetch_add(1, std::memory_order_relaxed); }
    ~Scope() { running_.fetch_sub(1, std::memory_order_relaxed); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
  };

  // Pieces of work running now (0 outside any pipeline, e.g. a bench's bare
  // network: it then runs as if alone).
  static int Now() { return running_.load(std::memory_order_relaxed); }

 private:
  static inline std::atomic<int> running_{0};
};

}  // namespace pmf::nn
