// Runs a float32 flat model layer by layer with pmf's own kernels for the 1x1
// convolutions (pointwise_convolution.h; an add that sums one into another
// value is folded into it) and the 3x3 depthwise ones
// (depthwise_convolution.h), every other layer as its own XNNPACK operator,
// in buffers planned once. Private to xnnpack_graph.cc, which uses
// it in place of XNNPACK's subgraph runtime when XnnpackGraphOptions asks
// for pointwise_kernels and the CPU has them.
//
// One set of packed weights serves the pool and the caller (XNNPACK's
// runtimes are bound to one thread pool: XnnpackGraph keeps two, +19 MB for
// MoveNet).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "depthwise_convolution.h"
#include "pmf/core/status.h"
#include "pmf/nn/flat_model.h"
#include "pointwise_convolution.h"

struct pthreadpool;
struct xnn_operator;

namespace pmf::nn {

class OperatorSequence {
 public:
  // Whether `model` can run so here: the CPU has the pointwise kernels and
  // every layer is a convolution, depthwise convolution, add, bilinear
  // resize or sigmoid (MoveNet's ops).
  static bool Supports(const FlatModel& model);

  // `shapes`: InferFlatShapes(model, ...). `input` and `outputs` (one per
  // model output) are the caller's buffers, with XNNPACK's extra bytes past
  // their ends; they and `model` must outlive the sequence. `pool` sizes
  // XNNPACK's tiles (any pool, or null, may run it after).
  static core::StatusOr<std::unique_ptr<OperatorSequence>> Create(
      const FlatModel& model, const std::vector<FlatShape>& shapes, const float* input,
      const std::vector<float*>& outputs, pthreadpool* pool);
  ~OperatorSequence();
  OperatorSequence(const OperatorSequence&) = delete;
  OperatorSequence& operator=(const OperatorSequence&) = delete;

  // One inference on `pool` (null: the calling thread alone).
  core::Status Run(pthreadpool* pool);

  // Layers run on pmf's kernel, and adds folded into them.
  std::size_t pointwise_layers() const { return pointwise_layers_; }
  std::size_t folded_adds() const { return folded_adds_; }
  // Depthwise layers run on pmf's kernel.
  std::size_t depthwise_layers() const { return depthwise_layers_; }

 private:
  struct OperatorDeleter {
    void operator()(xnn_operator* op) const;
  };
  // An XNNPACK operator (set up with its buffers), or one of pmf's kernels.
  struct Step {
    std::unique_ptr<xnn_operator, OperatorDeleter> op;
    std::unique_ptr<PointwiseConvolution> pointwise;
    std::unique_ptr<DepthwiseConvolution> depthwise;
    const float* input = nullptr;
    const float* residual = nullptr;
    float* output = nullptr;
    std::size_t pixels = 0;
    std::size_t layer = 0;  // for errors
  };

  OperatorSequence() = default;
  core::Status Build(const FlatModel& model, const std::vector<FlatShape>& shapes,
                     const float* input, const std::vector<float*>& outputs, pthreadpool* pool);

  std::vector<float> arena_;  // every value but the input and outputs
  std::vector<Step> steps_;
  std::size_t pointwise_layers_ = 0;
  std::size_t folded_adds_ = 0;
  std::size_t depthwise_layers_ = 0;
};

}  // namespace pmf::nn
