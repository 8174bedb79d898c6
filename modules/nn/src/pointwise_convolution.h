// pmf's own kernel for a 1x1 convolution (stride 1, no padding) on NHWC
// float32: output[pixel] = clamp(bias + filter * input[pixel] (+ residual)),
// a matrix product of pixels x input channels by input x output channels.
// Private to the nn module: operator_sequence.cc runs it in place of
// XNNPACK's convolution when the CPU has AVX-512.
//
// Why: MoveNet spends 80 % of its time in 1x1 convolutions, and XNNPACK
// 2022's AVX-512 GEMM (7x16 tiles: 7 accumulators for a 4-cycle FMA on two
// pipes, and 8 loads per 7 FMAs) ran them at 172-187 GFLOP/s on this
// EPYC (pmf-pose-layers, 1 thread, 2026-12-25), where one core's FMAs peak
// at ~231 GFLOP/s. Tiles of 8 pixels x 48 channels (24 accumulators, 11 loads
// per 24 FMAs) ran the same layers at 205-238 GFLOP/s. Each task walks one
// 48-channel panel of weights over its pixels, so a panel is read from L2
// once per task, not once per tile (XNNPACK reads a layer's whole weights
// once per 7 pixels: from L3 at MoveNet's 6x8 stage). A residual add that
// follows the convolution is folded into its store.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pmf/nn/flat_model.h"

struct pthreadpool;

namespace pmf::nn {

struct PointwiseTileArgs;  // one tile's pointers and sizes (the .cc)

class PointwiseConvolution {
 public:
  // Whether this CPU (and its OS) runs the AVX-512F kernels.
  static bool CpuSupported();

  // Packs `layer`'s OHWI [out, 1, 1, in] filter and bias (none = zeros) into
  // panels of output channels; the output is clamped to [output_min,
  // output_max] (the layer's own clamp, or that of an add folded into it).
  PointwiseConvolution(const FlatLayer& layer, float output_min, float output_max);

  // input: pixels x input_channels; residual (or null): pixels x
  // output_channels, added before the clamp; output: pixels x
  // output_channels. A null pool runs on the caller. flags: pthreadpool's.
  void Run(const float* input, const float* residual, float* output, std::size_t pixels,
           pthreadpool* pool, std::uint32_t flags) const;

  std::size_t input_channels() const { return input_channels_; }
  std::size_t output_channels() const { return output_channels_; }

 private:
  struct Task;
  static void RunTask(void* context, std::size_t panel, std::size_t block);

  std::size_t input_channels_ = 0;
  std::size_t output_channels_ = 0;
  void (*tile_)(const PointwiseTileArgs&) = nullptr;  // the kernel of this layer's tile shape
  int tile_rows_ = 0;                                 // pixels a tile computes
  std::size_t panel_width_ = 0;  // output channels of a panel: 16 x the tile's vectors
  std::size_t panels_ = 0;
  // Per panel: panel_width_ biases, then for each input channel the panel's
  // panel_width_ weights (zero past the last output channel).
  std::vector<float> packed_;
  float output_min_ = 0.0f, output_max_ = 0.0f;
};

}  // namespace pmf::nn
