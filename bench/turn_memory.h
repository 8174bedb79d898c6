// pmf-bench --turn-memory (issue 20): the resident memory of a real
// pmf-server process while three clients each send a CreateTargetModel turn
// of 200 1920x1080 frames with a FLOAT32 depth map at the same time, against
// the stated bound (start-up resident size + following.max_turn_memory_mb,
// docs/following.md "Memory"), and the idle resident size after the calls.
#pragma once

#include <string>

namespace pmf::bench {

struct TurnMemoryOptions {
  std::string server_binary;  // pmf-server; empty = next to pmf-bench
  std::string server_config;  // --config of the server; empty = its defaults
  int calls = 3;              // concurrent CreateTargetModel streams
  int frames = 200;           // frames per turn
};

// Prints the figures; returns the process exit code.
int RunTurnMemoryScenario(const TurnMemoryOptions& options);

}  // namespace pmf::bench
