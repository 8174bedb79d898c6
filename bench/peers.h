// pmf-bench --peers (issue 23): pmf against the runtimes a user could pick
// instead, side by side in one bench run, on a real photo:
//   pose network   pmf's XNNPACK network (pose::XnnpackNetwork::Run: input
//                  fill, graph Invoke, head copies) against onnxruntime 1.30
//                  CPU (onnxruntime-node, peers_onnxruntime.h) on the same
//                  weights and input, with pmf's default threads (onnxruntime's
//                  threads spin-waiting, its default, and sleeping) and with 1;
//   pose stage     pmf's MoveNetDetector::Detect (letterbox + network +
//                  decoding) against onnxruntime's network plus pmf's
//                  letterbox, NCHW input fill and decoding of onnxruntime's
//                  own heads, timed in this process;
//   face embedding per aligned chip: pmf's default backend (XNNPACK graph of
//                  dlib's ResNet) against dlib's own forward pass on OpenBLAS.
// Each pair runs in rounds of [pmf block, peer block] (who goes first
// alternates), so load changes on a shared machine hit both sides; the rows
// are the medians of all runs per side, then pmf/peer ratios, then the
// correctness lines (max |pmf - onnxruntime| on the heads of the same input,
// face descriptor distance between the two face backends).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "peers_onnxruntime.h"

namespace pmf::bench {

// Row names, as printed (tests/bench checks each is there; docs/speed.md quotes them).
inline constexpr const char* kPeerRows[] = {
    "pose network, pmf XNNPACK, default threads",   "pose network, onnxruntime, same threads",
    "pose network, pmf, default threads (pair 2)",  "pose network, onnxruntime, threads sleeping",
    "pose network, pmf XNNPACK, 1 thread",          "pose network, onnxruntime, 1 thread",
    "pose stage, pmf (letterbox+network+decode)",   "pose stage, onnxruntime + pmf lbox/decode",
    "face embedding per chip, pmf default backend", "face embedding per chip, dlib (OpenBLAS)",
};

struct PeersOptions {
  int runs = 20;   // timed runs per side per round (one block)
  int rounds = 5;  // rounds of [pmf block, peer block] per pair
  OnnxruntimePose::Paths onnxruntime = OnnxruntimePose::DefaultPaths();
  std::string blas_kernels;  // OpenBLAS's kernels, for the header line
};

// `frames`: 640x480 frames of the real photos; the first (named
// `first_frame_name`) is the pose input, every face found in them gives a
// chip. Prints the rows; returns the process exit code (2 when onnxruntime or
// its model is missing, with the setup command to run).
int RunPeers(const PeersOptions& options, const std::vector<cv::Mat>& frames,
             const std::string& first_frame_name);

}  // namespace pmf::bench
