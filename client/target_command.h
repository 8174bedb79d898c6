// `pmf target create|list|delete` and `pmf identify`: the SIFT target models
// of a running pmf-server's PersonFollowing service (CreateTargetModel,
// ListTargetModels, DeleteTargetModel, Identify).
//
// A recorded turn on disk (pmf target create NAME DIR): the colour frames of
// DIR in name order (*.png, *.jpg), each with its depth next to it as
// <stem>.depth.png, a 16-bit PNG in millimetres (0 = no depth), the format
// RealSense and ROS depth images are saved in.
#pragma once

namespace pmf::client {

// argv as main() got it, argv[1] == "target". Returns the process exit code.
int RunTargetCommand(int argc, char** argv);
// argv[1] == "identify".
int RunIdentifyCommand(int argc, char** argv);

}  // namespace pmf::client
