// The frames a warm stream does not show: the first Analyze after start-up,
// and the first after the server sat idle, against warm ones of the same
// photo on the same server (issue 18: the first after start-up took 27x a
// warm one in pose, the first after 5-90 s idle 2-6x, on another machine).
#pragma once

#include <string>

namespace pmf::bench {

// Prints the rows and their ratios to the warm median; false when a server
// did not start or a call failed. `server_config` empty: the defaults (then
// the idle rows also run with pose.keep_warm_idle_ms = 5000, for comparison).
bool PrintFirstFrameRows(const std::string& server_binary, const std::string& server_config,
                         const std::string& jpeg);

}  // namespace pmf::bench
