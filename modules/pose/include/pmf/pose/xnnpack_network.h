// MoveNet heads by XNNPACK from the flat model file (flat_model.h) that
// scripts/convert_movenet.py writes next to the ONNX model. The default
// backend: about three times as fast as OpenCV dnn on the same weights here.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pmf/nn/flat_model.h"
#include "pmf/nn/xnnpack_graph.h"
#include "pmf/pose/head_network.h"

namespace pmf::pose {

// The network's arithmetic (MoveNetConfig::precision).
struct XnnpackPrecision {
  bool int8 = false;
  // nn::ValueRanges file; empty = the flat file with the extension .ranges.
  std::string value_ranges_path;
};

// Where pmf-pose-precision --calibrate writes a flat file's value ranges.
std::string ValueRangesPathNextTo(const std::string& flat_path);

// BGR bytes -> MoveNet's normalised RGB floats, NHWC, into `nhwc`
// (rows x cols x 3 floats).
void FillNetworkInput(const cv::Mat& letterboxed_bgr, float* nhwc);

class XnnpackNetwork : public HeadNetwork {
 public:
  // Loads the flat file and compiles it for input_size (the detector's fixed
  // letterbox size). num_threads: XNNPACK's pool, caller included; 0 = the
  // machine's hardware threads. A missing or damaged file, or one without
  // MoveNet's six heads, is FAILED_PRECONDITION naming scripts/setup.
  static core::StatusOr<std::unique_ptr<XnnpackNetwork>> Create(const std::string& flat_path,
                                                                cv::Size input_size,
                                                                int num_threads);
  // int8: the value ranges file must match the model (FAILED_PRECONDITION
  // naming scripts/setup otherwise).
  static core::StatusOr<std::unique_ptr<XnnpackNetwork>> Create(const std::string& flat_path,
                                                                cv::Size input_size,
                                                                int num_threads,
                                                                const XnnpackPrecision& precision);

  // An input of another size (sides multiples of 32) recompiles the graph
  // for that size first, which takes milliseconds.
  core::StatusOr<HeadTensors> Run(const cv::Mat& letterboxed_bgr) override;
  std::string Name() const override { return "xnnpack"; }

  // The compiled network, for timing it alone (input() filled, Invoke()):
  // pmf-bench --peers. Valid until the next Run of another size.
  nn::XnnpackGraph& graph() { return *graph_; }

 private:
  XnnpackNetwork(std::shared_ptr<const nn::FlatModel> model, nn::XnnpackThreadpool threadpool,
                 std::array<std::size_t, kNumHeads> head_outputs)
      : model_(std::move(model)), threadpool_(std::move(threadpool)), head_outputs_(head_outputs) {}

  core::Status Compile(cv::Size input_size);
  HeadTensors CollectHeads();

  std::shared_ptr<const nn::FlatModel> model_;
  nn::XnnpackThreadpool threadpool_;
  std::array<std::size_t, kNumHeads> head_outputs_;  // model output index, HeadTensors order
  std::optional<nn::ValueRanges> int8_ranges_;       // set: int8 precision
  std::unique_ptr<nn::XnnpackGraph> graph_;
  cv::Size graph_size_;
  std::array<cv::Mat, kNumHeads> heads_;  // channel-major copies of the NHWC outputs
};

}  // namespace pmf::pose
