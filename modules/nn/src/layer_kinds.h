// What kind of layer a flat model's layer is, and who reads its values: the
// questions the rewrites (split_wide_blocks.cc) and pmf's own pointwise
// kernels (operator_sequence.cc) ask of a model. Private to the nn module.
#pragma once

#include <cmath>
#include <vector>

#include "pmf/nn/flat_model.h"

namespace pmf::nn {

// A 1x1 convolution, stride 1, no padding: a matrix product over the pixels.
inline bool IsPointwise(const FlatLayer& layer) {
  return layer.op == FlatOp::kConv2d && layer.kernel_height == 1 && layer.kernel_width == 1 &&
         layer.stride_height == 1 && layer.stride_width == 1 && layer.pad_top == 0 &&
         layer.pad_right == 0 && layer.pad_bottom == 0 && layer.pad_left == 0;
}

// No output clamp (-inf..inf).
inline bool IsLinear(const FlatLayer& layer) {
  return std::isinf(layer.output_min) && layer.output_min < 0 && std::isinf(layer.output_max) &&
         layer.output_max > 0;
}

// How many layers and outputs read each value (index = value id).
inline std::vector<int> Readers(const FlatModel& model) {
  std::vector<int> readers(model.layers.size() + 1, 0);
  for (const FlatLayer& layer : model.layers) {
    for (const std::uint32_t input : layer.inputs) {
      if (input != kFlatUnusedValue) ++readers[input];
    }
  }
  for (const FlatOutput& output : model.outputs) ++readers[output.value];
  return readers;
}

}  // namespace pmf::nn
