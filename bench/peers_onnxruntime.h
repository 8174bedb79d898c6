// The pose network on onnxruntime, the peer pmf-bench --peers measures pmf's
// XNNPACK network against: bench/peers/ort_pose.js run by Node.js as a child
// process (onnxruntime-node ships its CPU library but not its C headers, so
// the bench drives it over a pipe instead of linking it). The child keeps its
// session between calls, so timed blocks of it interleave with pmf's.
//
//   auto peer = OnnxruntimePose::Start(OnnxruntimePose::DefaultPaths(), input_nchw,
//                                      {256, 192}, /*threads=*/2, scratch_dir);
//   auto times_ms = (*peer)->Time(20);        // 20 session.run, one time each
//   auto heads = (*peer)->Heads();            // one run's outputs, as pmf's HeadTensors
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"
#include "pmf/pose/head_network.h"

namespace pmf::bench {

class OnnxruntimePose {
 public:
  struct Paths {
    std::filesystem::path node;    // the Node.js binary
    std::filesystem::path script;  // bench/peers/ort_pose.js
    std::filesystem::path module;  // the onnxruntime-node package folder
    std::filesystem::path model;   // the ONNX pose model with Clip bounds as inputs
  };
  // Where scripts/setup puts them (and this source tree's script).
  static Paths DefaultPaths();
  // FAILED_PRECONDITION naming scripts/setup when one of them is missing.
  static core::Status CheckPaths(const Paths& paths);

  // How onnxruntime's intra-op threads wait for work.
  enum class Waiting { kSpin, kSleep };  // kSpin: onnxruntime's default

  // Writes `input_nchw` (1 x 3 x size.height x size.width, normalised as pmf's
  // network input) into `scratch_dir`, starts the child with `threads` intra-op
  // threads and waits for its warm-up. `scratch_dir` also receives its outputs.
  static core::StatusOr<std::unique_ptr<OnnxruntimePose>> Start(
      const Paths& paths, const std::vector<float>& input_nchw, cv::Size size, int threads,
      Waiting waiting, const std::filesystem::path& scratch_dir);
  ~OnnxruntimePose();
  OnnxruntimePose(const OnnxruntimePose&) = delete;
  OnnxruntimePose& operator=(const OnnxruntimePose&) = delete;

  // `runs` session.run calls back to back: the wall time of each [ms].
  core::StatusOr<std::vector<double>> Time(int runs);

  // The outputs of one run (written at start), as channel-major mats in
  // pmf's head order, for DecodePeople and for comparing with pmf's heads.
  core::StatusOr<pose::HeadTensors> Heads() const;

  // "1.30.0": onnxruntime's version as the package reports it.
  const std::string& version() const { return version_; }
  // The Node.js child's process id (its threads are onnxruntime's).
  pid_t pid() const { return pid_; }

 private:
  OnnxruntimePose(pid_t pid, std::FILE* to_child, std::FILE* from_child, cv::Size size,
                  std::filesystem::path out_dir)
      : pid_(pid),
        to_child_(to_child),
        from_child_(from_child),
        size_(size),
        out_dir_(std::move(out_dir)) {}

  core::StatusOr<std::string> ReadLine();
  core::Status WaitUntilReady();

  pid_t pid_;
  std::FILE* to_child_;
  std::FILE* from_child_;
  cv::Size size_;
  std::filesystem::path out_dir_;
  std::string version_;
};

// BGR bytes -> normalised RGB floats, NCHW: the onnxruntime model's input.
std::vector<float> NchwInput(const cv::Mat& letterboxed_bgr);

}  // namespace pmf::bench
