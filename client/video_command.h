// `pmf video FILE`: every frame of a video through one StreamAnalyze call, so
// the server's tracker follows the people; a progress bar on the terminal,
// track ids and colours drawn on an output video, a summary of the tracks.
#pragma once

namespace pmf::client {

// argv as main() got it, argv[1] == "video". Returns the process exit code.
int RunVideoCommand(int argc, char** argv);

}  // namespace pmf::client
