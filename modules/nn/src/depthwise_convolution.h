// pmf's own kernel for a 3x3 depthwise convolution (depth multiplier 1,
// stride 1 or 2, any pads) on NHWC float32. Private to the nn module:
// operator_sequence.cc runs it in place of XNNPACK's operator when the CPU
// has AVX-512 (PointwiseConvolution::CpuSupported).
//
// Why: XNNPACK 2022's depthwise kernel (up16x9) computes one output pixel at
// a time from 9 input pointers, reloading the 9 filter vectors and the bias
// for every pixel: 19 loads per 9 FMAs. MoveNet's 26 depthwise layers took
// 1.74 ms of its 9.9 (pmf-pose-layers, 1 thread, 2026-12-25), those of 24
// channels at 48x64 as long as a layer of 240. Here a task keeps a 16-channel
// block's filter in registers and walks a row four output pixels at a time,
// each input vector loaded once for the outputs that read it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pmf/nn/flat_model.h"

struct pthreadpool;

namespace pmf::nn {

class DepthwiseConvolution {
 public:
  // Whether pmf's kernel computes `layer`: 3x3, depth multiplier 1, stride
  // 1 or 2 both ways, pads below 3.
  static bool Handles(const FlatLayer& layer);

  // `input` and `output`: the layer's shapes (InferFlatShapes).
  DepthwiseConvolution(const FlatLayer& layer, const FlatShape& input, const FlatShape& output);

  // input: in.height x in.width x channels; output: the layer's output. A
  // null pool runs on the caller. flags: pthreadpool's.
  void Run(const float* input, float* output, pthreadpool* pool, std::uint32_t flags) const;

 private:
  struct Task;
  static void RunTask(void* context, std::size_t row, std::size_t group);

  FlatShape in_{}, out_{};
  int stride_ = 1;
  int pad_top_ = 0, pad_left_ = 0;
  std::size_t blocks_ = 0;            // 16-channel blocks, the last maybe partial
  std::size_t blocks_per_group_ = 0;  // a task's blocks
  std::vector<float> filter_;         // [9][channels]
  std::vector<float> bias_;           // [channels], zeros when the layer has none
  std::vector<float> zero_row_;       // stands for the rows above and below the input
  float output_min_ = 0.0f, output_max_ = 0.0f;
};

}  // namespace pmf::nn
