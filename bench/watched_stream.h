// A robot's stream with operators watching it (issue 24, acceptance point 4):
// the same vtest stream's per-frame latency with no watcher and with three
// WatchStreams calls attached, on one server and one stream, in short
// interleaved blocks so the machine's drift falls on both alike.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace pmf::bench {

// Prints both rows, what the watchers received and the ratio of the
// medians; false when the server did not start or a call failed. The server
// runs `server_config` with watch.enabled added when the file does not
// configure a `watch` section itself (empty: the defaults plus that).
bool PrintWatchedStreamRows(const std::string& server_binary, const std::string& server_config,
                            const std::filesystem::path& scratch,
                            const std::vector<std::string>& video);

}  // namespace pmf::bench
