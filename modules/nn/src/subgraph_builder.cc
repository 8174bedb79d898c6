#include "subgraph_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"

namespace pmf::nn {
namespace {

// Levels of int8 and the symmetric filter bound (-127..127: XNNPACK's QC8
// filters leave out -128, as TensorFlow Lite's per-channel scheme does).
constexpr float kInt8Levels = 255.0f;
constexpr float kFilterBound = 127.0f;
// XNNPACK's QS8 sigmoid only takes this output quantization (0..1 in 256 steps).
constexpr QuantParams kSigmoidOutput{1.0f / 256.0f, -128};

const char* StatusName(xnn_status status) {
  switch (status) {
    case xnn_status_success:
      return "success";
    case xnn_status_uninitialized:
      return "uninitialized";
    case xnn_status_invalid_parameter:
      return "invalid parameter";
    case xnn_status_invalid_state:
      return "invalid state";
    case xnn_status_unsupported_parameter:
      return "unsupported parameter";
    case xnn_status_unsupported_hardware:
      return "unsupported hardware";
    case xnn_status_out_of_memory:
      return "out of memory";
  }
  return "unknown status";
}

const char* OpName(FlatOp op) {
  switch (op) {
    case FlatOp::kConv2d:
      return "conv2d";
    case FlatOp::kDepthwiseConv2d:
      return "depthwise conv2d";
    case FlatOp::kAdd:
      return "add";
    case FlatOp::kResizeBilinear:
      return "resize bilinear";
    case FlatOp::kSigmoid:
      return "sigmoid";
    case FlatOp::kMaxPool:
      return "max pool";
    case FlatOp::kAveragePool:
      return "average pool";
    case FlatOp::kGlobalAveragePool:
      return "global average pool";
    case FlatOp::kFullyConnected:
      return "fully connected";
    case FlatOp::kZeroPad:
      return "zero pad";
    case FlatOp::kPRelu:
      return "prelu";
  }
  return "unknown op";
}

bool HasInt8Node(FlatOp op) {
  return op == FlatOp::kConv2d || op == FlatOp::kDepthwiseConv2d || op == FlatOp::kAdd ||
         op == FlatOp::kResizeBilinear || op == FlatOp::kSigmoid;
}

std::array<std::size_t, 4> Dims(const FlatShape& shape) {
  return {1, shape.height, shape.width, shape.channels};
}

}  // namespace

core::Status FromXnn(xnn_status status, const std::string& what) {
  if (status == xnn_status_success) return absl::OkStatus();
  const std::string message = absl::StrCat("XNNPACK ", what, ": ", StatusName(status));
  switch (status) {
    case xnn_status_out_of_memory:
      return absl::ResourceExhaustedError(message);
    case xnn_status_unsupported_hardware:
      return absl::FailedPreconditionError(message + " (this CPU lacks what XNNPACK needs)");
    default:
      return absl::InternalError(message);
  }
}

QuantParams QuantParamsFor(ValueRange range) {
  const float lo = std::min(range.min, 0.0f);
  // A value that never left zero still needs a positive scale.
  const float hi = std::max({range.max, 0.0f, lo + 1e-6f});
  const float scale = (hi - lo) / kInt8Levels;
  const long zero_point = std::lround(-128.0f - lo / scale);
  return {scale, static_cast<std::int32_t>(std::clamp<long>(zero_point, -128, 127))};
}

// The first layer of the decoder: the one whose output the first bilinear
// upsampling reads (MoveNet's feature pyramid starts there); the layer count
// for a model without upsampling.
std::size_t DecoderStart(const FlatModel& model) {
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    const FlatLayer& layer = model.layers[i];
    if (layer.op == FlatOp::kResizeBilinear && layer.inputs[0] != kFlatInputValue) {
      return layer.inputs[0] - 1;  // value v is layer v - 1's output
    }
  }
  return model.layers.size();
}

std::vector<bool> Int8Layers(const FlatModel& model, const std::vector<FlatShape>& shapes,
                             const ValueRanges* ranges, std::uint32_t min_stride,
                             bool encoder_only) {
  std::vector<bool> int8(model.layers.size(), false);
  if (ranges == nullptr) return int8;
  const std::size_t encoder_end = encoder_only ? DecoderStart(model) : model.layers.size();
  const FlatShape& input = shapes[kFlatInputValue];
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    const FlatShape& output = shapes[i + 1];
    int8[i] = i < encoder_end && HasInt8Node(model.layers[i].op) &&
              output.height * min_stride <= input.height &&
              output.width * min_stride <= input.width;
  }
  return int8;
}

SubgraphBuilder::SubgraphBuilder(const FlatModel& model, const std::vector<FlatShape>& shapes,
                                 const float* zero_bias, const SubgraphPlan& plan,
                                 Int8Weights& weights, xnn_subgraph_t subgraph)
    : model_(model),
      shapes_(shapes),
      zero_bias_(zero_bias),
      plan_(plan),
      weights_(weights),
      subgraph_(subgraph),
      external_(shapes.size(), XNN_INVALID_VALUE_ID),
      ids_(shapes.size(), XNN_INVALID_VALUE_ID),
      converted_(shapes.size(), XNN_INVALID_VALUE_ID),
      quant_(shapes.size()) {
  const auto outputs = static_cast<std::uint32_t>(model.outputs.size());
  if (plan.expose_all_values) {
    for (std::uint32_t v = 1; v < shapes.size(); ++v) external_[v] = 1 + outputs + v;
  }
  external_[kFlatInputValue] = 0;
  for (std::uint32_t k = 0; k < outputs; ++k) external_[model.outputs[k].value] = 1 + k;
}

core::Status SubgraphBuilder::Build() {
  PMF_RETURN_IF_ERROR(DefineFloat(kFlatInputValue, 0, &ids_[kFlatInputValue]));
  for (std::size_t i = 0; i < model_.layers.size(); ++i) {
    const auto value = static_cast<std::uint32_t>(i + 1);
    const FlatLayer& layer = model_.layers[i];
    PMF_RETURN_IF_ERROR(DefineLayerOutput(value));
    const std::string what = absl::StrCat("layer ", i, " (", OpName(layer.op), ")");
    auto status = [&](const core::Status& s) {
      return s.ok() ? s : absl::Status(s.code(), absl::StrCat(what, ": ", s.message()));
    };
    PMF_RETURN_IF_ERROR(status(FromXnn(DefineNode(layer, value, IsInt8(value)), what)));
    PMF_RETURN_IF_ERROR(status(ExportInt8Output(value)));
  }
  return absl::OkStatus();
}

bool SubgraphBuilder::IsInt8(std::uint32_t value) const {
  return value != kFlatInputValue && plan_.int8_layers[value - 1];
}

// Resize and sigmoid dictate their outputs' quantization in XNNPACK; every
// other value is quantized over its calibrated range.
QuantParams SubgraphBuilder::OwnQuantParams(std::uint32_t value) const {
  if (value != kFlatInputValue) {
    const FlatLayer& layer = model_.layers[value - 1];
    if (layer.op == FlatOp::kResizeBilinear && IsInt8(value)) return quant_[layer.inputs[0]];
    if (layer.op == FlatOp::kSigmoid) return kSigmoidOutput;
  }
  return QuantParamsFor(plan_.ranges->ranges[value]);
}

core::Status SubgraphBuilder::DefineFloat(std::uint32_t value, std::uint32_t external_id,
                                          std::uint32_t* id) {
  std::uint32_t flags = 0;
  if (external_id != XNN_INVALID_VALUE_ID) {
    flags =
        value == kFlatInputValue ? XNN_VALUE_FLAG_EXTERNAL_INPUT : XNN_VALUE_FLAG_EXTERNAL_OUTPUT;
  }
  const auto dims = Dims(shapes_[value]);
  return FromXnn(xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, dims.size(), dims.data(),
                                         /*data=*/nullptr, external_id, flags, id),
                 absl::StrCat("value ", value));
}

core::Status SubgraphBuilder::DefineInt8(std::uint32_t value, std::uint32_t* id) {
  const auto dims = Dims(shapes_[value]);
  return FromXnn(xnn_define_quantized_tensor_value(
                     subgraph_, xnn_datatype_qint8, quant_[value].zero_point, quant_[value].scale,
                     dims.size(), dims.data(), /*data=*/nullptr, XNN_INVALID_VALUE_ID, 0, id),
                 absl::StrCat("int8 value ", value));
}

// An int8 layer's output is internal; an external one gets its float32
// copy after the node (ExportInt8Output).
core::Status SubgraphBuilder::DefineLayerOutput(std::uint32_t value) {
  if (!IsInt8(value)) return DefineFloat(value, external_[value], &ids_[value]);
  quant_[value] = OwnQuantParams(value);
  return DefineInt8(value, &ids_[value]);
}

core::Status SubgraphBuilder::ExportInt8Output(std::uint32_t value) {
  if (!IsInt8(value) || external_[value] == XNN_INVALID_VALUE_ID) return absl::OkStatus();
  PMF_RETURN_IF_ERROR(DefineFloat(value, external_[value], &converted_[value]));
  return FromXnn(xnn_define_convert(subgraph_, ids_[value], converted_[value], 0),
                 absl::StrCat("conversion of value ", value, " to float32"));
}

core::StatusOr<std::uint32_t> SubgraphBuilder::Input(std::uint32_t value, bool int8) {
  if (IsInt8(value) == int8) return ids_[value];
  if (converted_[value] == XNN_INVALID_VALUE_ID) {
    if (int8) {
      quant_[value] = OwnQuantParams(value);
      PMF_RETURN_IF_ERROR(DefineInt8(value, &converted_[value]));
    } else {
      PMF_RETURN_IF_ERROR(DefineFloat(value, XNN_INVALID_VALUE_ID, &converted_[value]));
    }
    PMF_RETURN_IF_ERROR(FromXnn(xnn_define_convert(subgraph_, ids_[value], converted_[value], 0),
                                absl::StrCat("conversion of value ", value)));
  }
  return converted_[value];
}

// A static tensor of float32 weights; XNNPACK keeps the pointer, so `data`
// must live as long as the runtime (the model and the graph's zero bias do).
xnn_status SubgraphBuilder::Weights(std::initializer_list<std::size_t> dims, const float* data,
                                    std::uint32_t* id) {
  const std::vector<std::size_t> shape(dims);
  return xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, shape.size(), shape.data(), data,
                                 XNN_INVALID_VALUE_ID, 0, id);
}

xnn_status SubgraphBuilder::DefineNode(const FlatLayer& layer, std::uint32_t value, bool int8) {
  auto first = Input(layer.inputs[0], int8);
  if (!first.ok()) return xnn_status_invalid_parameter;
  const std::uint32_t input = *first;
  const QuantParams input_params = int8 ? quant_[layer.inputs[0]] : QuantParams{};
  const std::uint32_t output = ids_[value];
  switch (layer.op) {
    case FlatOp::kConv2d:
      return Convolution(layer, input, input_params, output, int8);
    case FlatOp::kDepthwiseConv2d:
      return Depthwise(layer, input, input_params, output, int8);
    case FlatOp::kAdd: {
      auto second = Input(layer.inputs[1], int8);
      if (!second.ok()) return xnn_status_invalid_parameter;
      return xnn_define_add2(subgraph_, layer.output_min, layer.output_max, input, *second, output,
                             0);
    }
    case FlatOp::kResizeBilinear: {
      // No flag = half-pixel centres (TF's half_pixel_centers=True);
      // XNN_FLAG_TENSORFLOW_LEGACY_MODE would be TF1's corner-anchored
      // sampling. Pinned by tests/nn/xnnpack_graph_test.cc.
      const FlatShape& shape = shapes_[value];
      return xnn_define_static_resize_bilinear_2d(subgraph_, shape.height, shape.width, input,
                                                  output, 0);
    }
    case FlatOp::kSigmoid:
      return xnn_define_sigmoid(subgraph_, input, output, 0);
    case FlatOp::kMaxPool:
      return xnn_define_max_pooling_2d(subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom,
                                       layer.pad_left, layer.kernel_height, layer.kernel_width,
                                       layer.stride_height, layer.stride_width,
                                       /*dilation_height=*/1, /*dilation_width=*/1,
                                       layer.output_min, layer.output_max, input, output, 0);
    case FlatOp::kAveragePool:
      return xnn_define_average_pooling_2d(
          subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
          layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
          layer.output_min, layer.output_max, input, output, 0);
    case FlatOp::kGlobalAveragePool:
      return xnn_define_global_average_pooling_2d(subgraph_, layer.output_min, layer.output_max,
                                                  input, output, 0);
    case FlatOp::kFullyConnected:
      return FullyConnected(layer, input, output);
    case FlatOp::kZeroPad: {
      // NHWC: nothing before the batch; pads in px; new channels last.
      const std::array<std::size_t, XNN_MAX_TENSOR_DIMS> before = {0, layer.pad_top, layer.pad_left,
                                                                   0};
      const std::array<std::size_t, XNN_MAX_TENSOR_DIMS> after = {
          0, layer.pad_bottom, layer.pad_right, layer.output_channels - layer.input_channels};
      return xnn_define_static_constant_pad(subgraph_, before.data(), after.data(), 0.0f, input,
                                            output, 0);
    }
    case FlatOp::kPRelu: {
      std::uint32_t slope = XNN_INVALID_VALUE_ID;
      const xnn_status status = Weights({layer.output_channels}, layer.filter.data(), &slope);
      if (status != xnn_status_success) return status;
      return xnn_define_prelu(subgraph_, input, slope, output, 0);
    }
  }
  return xnn_status_invalid_parameter;
}

xnn_status SubgraphBuilder::FilterAndBias(const FlatLayer& layer,
                                          std::vector<std::size_t> filter_dims,
                                          std::size_t channel_dim, bool bias_required, bool int8,
                                          QuantParams input, std::uint32_t* filter,
                                          std::uint32_t* bias) {
  if (int8) return Int8FilterAndBias(layer, filter_dims, channel_dim, input, filter, bias);
  xnn_status status =
      xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, filter_dims.size(), filter_dims.data(),
                              layer.filter.data(), XNN_INVALID_VALUE_ID, 0, filter);
  if (status != xnn_status_success || (layer.bias.empty() && !bias_required)) return status;
  const float* bias_data = layer.bias.empty() ? zero_bias_ : layer.bias.data();
  return Weights({layer.output_channels}, bias_data, bias);
}

// Filters symmetric per output channel over their largest magnitude; the
// bias in int32 at the scale of input x filter, as the QS8 kernels add it.
xnn_status SubgraphBuilder::Int8FilterAndBias(const FlatLayer& layer,
                                              const std::vector<std::size_t>& filter_dims,
                                              std::size_t channel_dim, QuantParams input,
                                              std::uint32_t* filter, std::uint32_t* bias) {
  const std::size_t channels = layer.output_channels;
  const std::size_t count = layer.filter.size();
  // Channel of element k: OHWI filters keep a channel's elements together,
  // depthwise [1, kh, kw, C] ones interleave them.
  auto channel_of = [&](std::size_t k) {
    return channel_dim == 0 ? k / (count / channels) : k % channels;
  };
  std::vector<float> scales(channels, 0.0f);
  for (std::size_t k = 0; k < count; ++k) {
    scales[channel_of(k)] = std::max(scales[channel_of(k)], std::fabs(layer.filter[k]));
  }
  for (float& scale : scales) scale = scale > 0.0f ? scale / kFilterBound : 1.0f;
  std::vector<std::int8_t> quantized(count);
  for (std::size_t k = 0; k < count; ++k) {
    quantized[k] = static_cast<std::int8_t>(std::clamp<long>(
        std::lround(layer.filter[k] / scales[channel_of(k)]), -kFilterBound, kFilterBound));
  }
  std::vector<float> bias_scales(channels);
  std::vector<std::int32_t> biases(channels, 0);
  for (std::size_t c = 0; c < channels; ++c) {
    bias_scales[c] = input.scale * scales[c];
    const double real = layer.bias.empty() ? 0.0 : layer.bias[c];
    biases[c] = static_cast<std::int32_t>(std::clamp<double>(
        std::round(real / bias_scales[c]), std::numeric_limits<std::int32_t>::min(),
        std::numeric_limits<std::int32_t>::max()));
  }
  weights_.filters.push_back(std::move(quantized));
  weights_.biases.push_back(std::move(biases));
  weights_.scales.push_back(std::move(scales));
  weights_.scales.push_back(std::move(bias_scales));
  const float* filter_scales = weights_.scales[weights_.scales.size() - 2].data();
  xnn_status status = xnn_define_channelwise_quantized_tensor_value(
      subgraph_, xnn_datatype_qcint8, filter_scales, filter_dims.size(), channel_dim,
      filter_dims.data(), weights_.filters.back().data(), XNN_INVALID_VALUE_ID, 0, filter);
  if (status != xnn_status_success) return status;
  const std::array<std::size_t, 1> bias_dims = {channels};
  return xnn_define_channelwise_quantized_tensor_value(
      subgraph_, xnn_datatype_qcint32, weights_.scales.back().data(), bias_dims.size(), 0,
      bias_dims.data(), weights_.biases.back().data(), XNN_INVALID_VALUE_ID, 0, bias);
}

xnn_status SubgraphBuilder::Convolution(const FlatLayer& layer, std::uint32_t input,
                                        QuantParams input_params, std::uint32_t output, bool int8) {
  std::uint32_t filter = XNN_INVALID_VALUE_ID;
  std::uint32_t bias = XNN_INVALID_VALUE_ID;
  const xnn_status status = FilterAndBias(
      layer, {layer.output_channels, layer.kernel_height, layer.kernel_width, layer.input_channels},
      /*channel_dim=*/0, /*bias_required=*/true, int8, input_params, &filter, &bias);
  if (status != xnn_status_success) return status;
  return xnn_define_convolution_2d(
      subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
      layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
      /*dilation_height=*/1, /*dilation_width=*/1, /*groups=*/1, layer.input_channels,
      layer.output_channels, layer.output_min, layer.output_max, input, filter, bias, output, 0);
}

xnn_status SubgraphBuilder::FullyConnected(const FlatLayer& layer, std::uint32_t input,
                                           std::uint32_t output) {
  std::uint32_t filter = XNN_INVALID_VALUE_ID;
  std::uint32_t bias = XNN_INVALID_VALUE_ID;  // this node may go without one
  const xnn_status status =
      FilterAndBias(layer, {layer.output_channels, layer.input_channels}, /*channel_dim=*/0,
                    /*bias_required=*/false, /*int8=*/false, {}, &filter, &bias);
  if (status != xnn_status_success) return status;
  return xnn_define_fully_connected(subgraph_, layer.output_min, layer.output_max, input, filter,
                                    bias, output, 0);
}

xnn_status SubgraphBuilder::Depthwise(const FlatLayer& layer, std::uint32_t input,
                                      QuantParams input_params, std::uint32_t output, bool int8) {
  std::uint32_t filter = XNN_INVALID_VALUE_ID;
  std::uint32_t bias = XNN_INVALID_VALUE_ID;
  // The QS8 node needs a bias; the float32 one may go without.
  const xnn_status status =
      FilterAndBias(layer, {1, layer.kernel_height, layer.kernel_width, layer.output_channels},
                    /*channel_dim=*/3, /*bias_required=*/int8, int8, input_params, &filter, &bias);
  if (status != xnn_status_success) return status;
  return xnn_define_depthwise_convolution_2d(
      subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
      layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
      /*dilation_height=*/1, /*dilation_width=*/1, layer.depth_multiplier, layer.input_channels,
      layer.output_min, layer.output_max, input, filter, bias, output, 0);
}

}  // namespace pmf::nn
