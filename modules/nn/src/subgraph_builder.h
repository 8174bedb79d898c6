// Defines a flat model's values and nodes in an XNNPACK subgraph, each layer
// in float32 or (with value ranges) on 8-bit integers, with conversion nodes
// where a value crosses between the two. Private to xnnpack_graph.cc;
// operator_sequence.cc shares FromXnn and kExtraFloats.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <xnnpack.h>

#include "pmf/core/status.h"
#include "pmf/nn/flat_model.h"
#include "pmf/nn/value_ranges.h"

namespace pmf::nn {

// Quantized weights handed to XNNPACK, which keeps pointers to them (and to
// their per-channel scales): they must live as long as the runtimes.
struct Int8Weights {
  std::vector<std::vector<std::int8_t>> filters;
  std::vector<std::vector<std::int32_t>> biases;
  std::vector<std::vector<float>> scales;
};

// XNNPACK may read (never write) this far past the end of a tensor: every
// buffer handed to it has these floats more.
inline constexpr std::size_t kExtraFloats = (XNN_EXTRA_BYTES + sizeof(float) - 1) / sizeof(float);

// OK, or the XNNPACK status as an absl::Status naming `what`.
core::Status FromXnn(xnn_status status, const std::string& what);

// Per-tensor asymmetric 8-bit quantization: real = scale * (q - zero_point).
struct QuantParams {
  float scale = 1.0f;
  std::int32_t zero_point = 0;
};

// The parameters that cover `range` and zero (XNNPACK's clamps and implicit
// padding need an exact zero) with the 256 levels of int8.
QuantParams QuantParamsFor(ValueRange range);

// Which layers run on int8 (XnnpackGraphOptions): those with an op XNNPACK
// has QS8 nodes for, whose output is at least min_stride times smaller than
// the input on both sides, and with encoder_only, before the decoder (the
// layer the first bilinear upsampling reads and all after it). All false
// when ranges is null.
std::vector<bool> Int8Layers(const FlatModel& model, const std::vector<FlatShape>& shapes,
                             const ValueRanges* ranges, std::uint32_t min_stride,
                             bool encoder_only);

struct SubgraphPlan {
  const ValueRanges* ranges = nullptr;  // needed when any layer is int8
  std::vector<bool> int8_layers;        // per layer
  // External ids: 0 is the input, 1 + k the k-th model output; with
  // expose_all_values, value v (not the input nor an output) also gets
  // 1 + outputs + v.
  bool expose_all_values = false;
};

class SubgraphBuilder {
 public:
  // zero_bias: at least as many zeros as the widest convolution without a
  // bias has output channels (this XNNPACK's convolution node needs a bias).
  SubgraphBuilder(const FlatModel& model, const std::vector<FlatShape>& shapes,
                  const float* zero_bias, const SubgraphPlan& plan, Int8Weights& weights,
                  xnn_subgraph_t subgraph);

  core::Status Build();

 private:
  std::uint32_t ExternalId(std::uint32_t value) const;
  bool IsInt8(std::uint32_t value) const;
  QuantParams OwnQuantParams(std::uint32_t value) const;
  core::Status DefineFloat(std::uint32_t value, std::uint32_t external_id, std::uint32_t* id);
  core::Status DefineInt8(std::uint32_t value, std::uint32_t* id);
  core::Status DefineLayerOutput(std::uint32_t value);
  core::Status ExportInt8Output(std::uint32_t value);
  // Value `value` in the given precision, converted (once) when it was
  // computed in the other one.
  core::StatusOr<std::uint32_t> Input(std::uint32_t value, bool int8);

  xnn_status DefineNode(const FlatLayer& layer, std::uint32_t value, bool int8);
  xnn_status Weights(std::initializer_list<std::size_t> dims, const float* data, std::uint32_t* id);
  // Filter and bias, float32 or (int8) quantized per output channel.
  xnn_status FilterAndBias(const FlatLayer& layer, std::vector<std::size_t> filter_dims,
                           std::size_t channel_dim, bool bias_required, bool int8,
                           QuantParams input, std::uint32_t* filter, std::uint32_t* bias);
  xnn_status Int8FilterAndBias(const FlatLayer& layer, const std::vector<std::size_t>& filter_dims,
                               std::size_t channel_dim, QuantParams input, std::uint32_t* filter,
                               std::uint32_t* bias);
  xnn_status Convolution(const FlatLayer& layer, std::uint32_t input, QuantParams input_params,
                         std::uint32_t output, bool int8);
  xnn_status Depthwise(const FlatLayer& layer, std::uint32_t input, QuantParams input_params,
                       std::uint32_t output, bool int8);
  xnn_status FullyConnected(const FlatLayer& layer, std::uint32_t input, std::uint32_t output);

  const FlatModel& model_;
  const std::vector<FlatShape>& shapes_;
  const float* zero_bias_;
  const SubgraphPlan& plan_;
  Int8Weights& weights_;
  xnn_subgraph_t subgraph_;
  std::vector<std::uint32_t> external_;   // external id per value, or XNN_INVALID_VALUE_ID
  std::vector<std::uint32_t> ids_;        // XNNPACK id of each value as computed
  std::vector<std::uint32_t> converted_;  // its copy in the other precision, once made
  std::vector<QuantParams> quant_;        // of each int8 value (own or converted copy)
};

}  // namespace pmf::nn
