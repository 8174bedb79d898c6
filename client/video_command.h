// `pmf video FILE`: the frames of a video (all, or from --start every Nth)
// through one StreamAnalyze call on a stream of its own, so the server's
// tracker follows the people; a progress bar on the terminal, per-frame JSON
// lines or a CSV of the tracks, track ids, colours and trails drawn on an
// output video, a summary of the tracks.
#pragma once

namespace pmf::client {

// argv as main() got it, argv[1] == "video". Returns the process exit code.
int RunVideoCommand(int argc, char** argv);

}  // namespace pmf::client
