// Layers of the flat XNNPACK model for hand-built test networks.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "pmf/nn/flat_model.h"

namespace pmf::nn::testing {

// An add, resize, sigmoid or global average pool layer: channels kept,
// output unclamped.
inline FlatLayer ElementwiseLayer(FlatOp op, std::uint32_t channels, std::uint32_t input,
                                  std::uint32_t second_input = kFlatUnusedValue) {
  FlatLayer layer;
  layer.op = op;
  layer.inputs = {input, second_input};
  layer.input_channels = layer.output_channels = channels;
  layer.output_min = -std::numeric_limits<float>::infinity();
  layer.output_max = std::numeric_limits<float>::infinity();
  return layer;
}

// Bilinear upscaling by `factor` both ways.
inline FlatLayer ResizeLayer(std::uint32_t channels, std::uint32_t input, std::uint32_t factor) {
  FlatLayer layer = ElementwiseLayer(FlatOp::kResizeBilinear, channels, input);
  layer.stride_height = layer.stride_width = factor;
  return layer;
}

// A max or average pool over kernel x kernel windows every `stride` px, no
// pads (dlib's pools with a stride above 1 have none).
inline FlatLayer PoolLayer(FlatOp op, std::uint32_t channels, std::uint32_t input,
                           std::uint32_t kernel, std::uint32_t stride) {
  FlatLayer layer = ElementwiseLayer(op, channels, input);
  layer.kernel_height = layer.kernel_width = kernel;
  layer.stride_height = layer.stride_width = stride;
  return layer;
}

// A fully connected layer on a 1x1 value; filter [out, in] row-major, bias
// empty or one per output channel.
inline FlatLayer FullyConnectedLayer(std::uint32_t input_channels, std::uint32_t output_channels,
                                     std::uint32_t input, std::vector<float> filter,
                                     std::vector<float> bias = {}) {
  FlatLayer layer = ElementwiseLayer(FlatOp::kFullyConnected, input_channels, input);
  layer.output_channels = output_channels;
  layer.filter = std::move(filter);
  layer.bias = std::move(bias);
  return layer;
}

// Zeros around the image (pads in px: top, right, bottom, left), then
// output_channels - input_channels zero channels after the input's.
inline FlatLayer ZeroPadLayer(std::uint32_t input_channels, std::uint32_t output_channels,
                              std::uint32_t input, std::array<std::uint32_t, 4> pads_trbl) {
  FlatLayer layer = ElementwiseLayer(FlatOp::kZeroPad, input_channels, input);
  layer.output_channels = output_channels;
  layer.pad_top = pads_trbl[0];
  layer.pad_right = pads_trbl[1];
  layer.pad_bottom = pads_trbl[2];
  layer.pad_left = pads_trbl[3];
  return layer;
}

// PReLU with one slope per channel (filter = slopes), no clamp.
inline FlatLayer PReluLayer(std::uint32_t input, std::vector<float> slopes) {
  FlatLayer layer =
      ElementwiseLayer(FlatOp::kPRelu, static_cast<std::uint32_t>(slopes.size()), input);
  layer.filter = std::move(slopes);
  return layer;
}

}  // namespace pmf::nn::testing
