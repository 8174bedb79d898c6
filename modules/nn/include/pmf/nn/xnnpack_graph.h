// A flat model (flat_model.h) compiled by XNNPACK's subgraph API for one input
// size: NHWC float32 in, the model's outputs NHWC float32 out. XNNPACK's own
// headers stay in the .cc; callers see plain float buffers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/nn/flat_model.h"
#include "pmf/nn/pool_or_caller.h"
#include "pmf/nn/value_ranges.h"

// XNNPACK's and pthreadpool's opaque handles.
struct pthreadpool;
struct xnn_external_value;
struct xnn_runtime;
struct xnn_subgraph;

namespace pmf::nn {

class OperatorSequence;

// XNNPACK's worker threads, shared by the graphs of one network.
using XnnpackThreadpool = std::shared_ptr<pthreadpool>;

// A pool of num_threads threads, the caller included (0 = the machine's
// hardware threads; 1 = run on the caller only).
core::StatusOr<XnnpackThreadpool> MakeXnnpackThreadpool(int num_threads);

// How a graph computes: float32 throughout (the default), or with its deep
// layers on 8-bit integers.
struct XnnpackGraphOptions {
  // Non-null: the layers int8_min_stride and int8_encoder_only pick run on
  // XNNPACK's QS8 operators, values quantized per tensor over these ranges
  // (one per value id), filters per output channel; the other layers stay
  // float32, with conversions between. Must outlive Create only.
  const ValueRanges* int8_ranges = nullptr;
  // Layers whose output is at least this many times smaller than the input
  // (both sides). 32, with int8_encoder_only: MoveNet's deepest stage (6x8
  // at 256x192, 14 layers), whose int8 kept the labelled photos' keypoints
  // within the tolerance of docs/pose-precision.md; from 16 or 8 on, int8
  // ran faster still but moved knees and hips by more.
  std::uint32_t int8_min_stride = 32;
  // Only the layers before the decoder: the layer the first bilinear
  // upsampling reads, and everything after it, stay float32 (MoveNet's
  // feature pyramid and heads: int8 there moved the keypoints most).
  bool int8_encoder_only = true;
  // Every value becomes readable with value() after Invoke (float32 only):
  // the calibration run that measures ValueRanges. Slower (no buffer reuse).
  bool expose_all_values = false;
  // Float32 only (ignored with int8_ranges or expose_all_values): above 0,
  // pointwise blocks (expand -> depthwise -> project) whose 1x1 weights
  // exceed this many bytes run as narrower pieces summed back
  // (split_wide_blocks.h): XNNPACK's GEMM reads a layer's weights once per 7
  // output pixels, so weights that fit the core's L2 are read from there.
  std::size_t split_weights_above_bytes = 0;
  // Float32 only (ignored with int8_ranges or expose_all_values): run the
  // 1x1 and 3x3 depthwise convolutions on pmf's own AVX-512 kernels and the
  // other layers as separate XNNPACK operators, when the CPU has AVX-512F and
  // every layer is a convolution, depthwise convolution, add, resize or
  // sigmoid; otherwise XNNPACK's subgraph runtime as without it. Why:
  // src/pointwise_convolution.h and src/depthwise_convolution.h.
  bool pointwise_kernels = false;
};

class XnnpackGraph {
 public:
  // Compiles `model` for an input of height x width (XNNPACK packs the weights
  // here, so this takes a few milliseconds). XNNPACK statuses come back with
  // the failing layer named; the CPU lacking what XNNPACK needs is
  // FAILED_PRECONDITION. A null threadpool runs on the caller only.
  static core::StatusOr<std::unique_ptr<XnnpackGraph>> Create(
      std::shared_ptr<const FlatModel> model, std::uint32_t height, std::uint32_t width,
      XnnpackThreadpool threadpool);
  static core::StatusOr<std::unique_ptr<XnnpackGraph>> Create(
      std::shared_ptr<const FlatModel> model, std::uint32_t height, std::uint32_t width,
      XnnpackThreadpool threadpool, const XnnpackGraphOptions& options);
  ~XnnpackGraph();
  // Whether XnnpackGraphOptions::pointwise_kernels would take effect for
  // `model` on this CPU.
  static bool PointwiseKernelsRun(const FlatModel& model);
  XnnpackGraph(const XnnpackGraph&) = delete;
  XnnpackGraph& operator=(const XnnpackGraph&) = delete;

  // [1, height, width, input_channels] NHWC; fill it, then Invoke.
  float* input() { return input_.data(); }
  const FlatShape& input_shape() const { return input_shape_; }

  // Runs on the thread pool or on the caller alone, whichever has lately been
  // faster (pool_or_caller.h): a busy machine makes the pool's per-operator
  // joins slow.
  core::Status Invoke();
  // Runs on the calling thread alone, for callers that already run several
  // graphs in parallel.
  core::Status InvokeOnCaller();
  const PoolOrCaller& threading() const { return threading_; }

  // The k-th of model.outputs after Invoke: [1, h, w, channels] NHWC.
  const float* output(std::size_t k) const { return outputs_[k].data(); }
  const FlatShape& output_shape(std::size_t k) const { return output_shapes_[k]; }

  // Every value's elements (index = flat value id) after Invoke; empty
  // unless created with expose_all_values.
  const std::vector<std::span<const float>>& values() const { return value_views_; }
  // Layers running on 8-bit integers.
  std::size_t int8_layers() const { return int8_layers_; }
  // Layers running on pmf's 1x1 and depthwise kernels (0 unless
  // pointwise_kernels took effect).
  std::size_t pointwise_layers() const;
  std::size_t depthwise_layers() const;

 private:
  struct RuntimeDeleter {
    void operator()(xnn_runtime* runtime) const;
  };

  XnnpackGraph() = default;
  core::Status Build(const std::vector<FlatShape>& shapes, const XnnpackGraphOptions& options);
  void ExposeAllValues(const std::vector<FlatShape>& shapes,
                       std::vector<xnn_external_value>& externals);
  using Runtime = std::unique_ptr<xnn_runtime, RuntimeDeleter>;
  core::StatusOr<Runtime> CreateRuntime(xnn_subgraph* subgraph, pthreadpool* threadpool,
                                        const std::vector<xnn_external_value>& externals);
  void AllocateInputAndOutputs(const std::vector<FlatShape>& shapes);
  core::Status BuildSequence(const std::vector<FlatShape>& shapes);
  bool HasCallerMode() const;
  core::Status RunOn(PoolOrCaller::Mode mode);

  std::shared_ptr<const FlatModel> model_;  // XNNPACK may keep pointers to its weights
  XnnpackThreadpool threadpool_;
  std::vector<float> zero_bias_;  // stands in for missing convolution biases
  // Quantized weights, kept for XNNPACK (which keeps pointers to them and to
  // their per-channel scales).
  std::vector<std::vector<std::int8_t>> int8_filters_;
  std::vector<std::vector<std::int32_t>> int32_biases_;
  std::vector<std::vector<float>> channel_scales_;
  std::size_t int8_layers_ = 0;
  // Both runtimes hold their own packed weights (+19 MB for MoveNet); the
  // caller-only one is null when the pool has a single thread.
  Runtime pooled_runtime_, caller_runtime_;  // destroyed first
  // Instead of the runtimes, with pointwise_kernels: one set of operators
  // for the pool and the caller.
  std::unique_ptr<OperatorSequence> sequence_;
  PoolOrCaller threading_;
  FlatShape input_shape_;
  std::vector<float> input_;
  std::vector<std::vector<float>> outputs_;
  std::vector<FlatShape> output_shapes_;
  std::vector<std::vector<float>> all_values_;  // expose_all_values only
  std::vector<std::span<const float>> value_views_;
};

}  // namespace pmf::nn
