#include "pmf/nn/xnnpack_graph.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include <pthreadpool.h>
#include <xnnpack.h>

#include "absl/strings/str_cat.h"
#include "pmf/nn/concurrent_work.h"

namespace pmf::nn {
namespace {

// XNNPACK may read (never write) this far past the end of a tensor.
constexpr std::size_t kExtraFloats = (XNN_EXTRA_BYTES + sizeof(float) - 1) / sizeof(float);
// Workers go back to the scheduler after each inference instead of spinning:
// on a 2-core robot a spinning worker would take the core that decoding, gRPC
// and the other stages need. Measured with pmf-bench: same pose median (8.6
// vs 8.8 ms). No FP16 or sparse hints: the network is dense float32.
constexpr std::uint32_t kRuntimeFlags = XNN_FLAG_YIELD_WORKERS;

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

core::Status InitializeXnnpack() {
  static std::once_flag once;
  static xnn_status status = xnn_status_uninitialized;
  std::call_once(once, [] { status = xnn_initialize(/*allocator=*/nullptr); });
  return FromXnn(status, "initialisation");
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

struct SubgraphDeleter {
  void operator()(xnn_subgraph* subgraph) const { xnn_delete_subgraph(subgraph); }
};
using Subgraph = std::unique_ptr<xnn_subgraph, SubgraphDeleter>;

// Defines a model's values and nodes in an XNNPACK subgraph. External ids:
// 0 is the input, 1 + k the k-th model output.
class SubgraphBuilder {
 public:
  // zero_bias: at least as many zeros as the widest convolution without a
  // bias has output channels (this XNNPACK's convolution node needs a bias).
  SubgraphBuilder(const FlatModel& model, const std::vector<FlatShape>& shapes,
                  const float* zero_bias, xnn_subgraph_t subgraph)
      : model_(model),
        shapes_(shapes),
        zero_bias_(zero_bias),
        subgraph_(subgraph),
        ids_(shapes.size()) {}

  core::Status Build() {
    PMF_RETURN_IF_ERROR(
        DefineValue(kFlatInputValue, /*external_id=*/0, XNN_VALUE_FLAG_EXTERNAL_INPUT));
    std::vector<std::uint32_t> external(shapes_.size(), XNN_INVALID_VALUE_ID);
    for (std::size_t k = 0; k < model_.outputs.size(); ++k) {
      external[model_.outputs[k].value] = static_cast<std::uint32_t>(1 + k);
    }
    for (std::size_t i = 0; i < model_.layers.size(); ++i) {
      const std::uint32_t value = static_cast<std::uint32_t>(i + 1);
      const bool is_output = external[value] != XNN_INVALID_VALUE_ID;
      PMF_RETURN_IF_ERROR(
          DefineValue(value, external[value], is_output ? XNN_VALUE_FLAG_EXTERNAL_OUTPUT : 0));
      const FlatLayer& layer = model_.layers[i];
      PMF_RETURN_IF_ERROR(FromXnn(DefineNode(layer, value),
                                  absl::StrCat("layer ", i, " (", OpName(layer.op), ")")));
    }
    return absl::OkStatus();
  }

 private:
  core::Status DefineValue(std::uint32_t value, std::uint32_t external_id, std::uint32_t flags) {
    const FlatShape& shape = shapes_[value];
    const std::array<std::size_t, 4> dims = {1, shape.height, shape.width, shape.channels};
    return FromXnn(xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, dims.size(), dims.data(),
                                           /*data=*/nullptr, external_id, flags, &ids_[value]),
                   absl::StrCat("value ", value));
  }

  // A static tensor of weights; XNNPACK keeps the pointer, so `data` must
  // live as long as the runtime (the model and the graph's zero bias do).
  xnn_status Weights(std::initializer_list<std::size_t> dims, const float* data,
                     std::uint32_t* id) {
    const std::vector<std::size_t> shape(dims);
    return xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, shape.size(), shape.data(), data,
                                   XNN_INVALID_VALUE_ID, 0, id);
  }

  xnn_status DefineNode(const FlatLayer& layer, std::uint32_t value) {
    const std::uint32_t input = ids_[layer.inputs[0]];
    const std::uint32_t output = ids_[value];
    switch (layer.op) {
      case FlatOp::kConv2d:
        return Convolution(layer, input, output);
      case FlatOp::kDepthwiseConv2d:
        return Depthwise(layer, input, output);
      case FlatOp::kAdd:
        return xnn_define_add2(subgraph_, layer.output_min, layer.output_max, input,
                               ids_[layer.inputs[1]], output, 0);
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
        return xnn_define_max_pooling_2d(
            subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
            layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
            /*dilation_height=*/1, /*dilation_width=*/1, layer.output_min, layer.output_max, input,
            output, 0);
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
        const std::array<std::size_t, XNN_MAX_TENSOR_DIMS> before = {0, layer.pad_top,
                                                                     layer.pad_left, 0};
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

  xnn_status Convolution(const FlatLayer& layer, std::uint32_t input, std::uint32_t output) {
    std::uint32_t filter = XNN_INVALID_VALUE_ID;
    std::uint32_t bias = XNN_INVALID_VALUE_ID;
    xnn_status status = Weights(
        {layer.output_channels, layer.kernel_height, layer.kernel_width, layer.input_channels},
        layer.filter.data(), &filter);
    const float* bias_data = layer.bias.empty() ? zero_bias_ : layer.bias.data();
    if (status == xnn_status_success) status = Weights({layer.output_channels}, bias_data, &bias);
    if (status != xnn_status_success) return status;
    return xnn_define_convolution_2d(
        subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
        layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
        /*dilation_height=*/1, /*dilation_width=*/1, /*groups=*/1, layer.input_channels,
        layer.output_channels, layer.output_min, layer.output_max, input, filter, bias, output, 0);
  }

  xnn_status FullyConnected(const FlatLayer& layer, std::uint32_t input, std::uint32_t output) {
    std::uint32_t filter = XNN_INVALID_VALUE_ID;
    std::uint32_t bias = XNN_INVALID_VALUE_ID;  // this node may go without one
    xnn_status status =
        Weights({layer.output_channels, layer.input_channels}, layer.filter.data(), &filter);
    if (status == xnn_status_success && !layer.bias.empty()) {
      status = Weights({layer.output_channels}, layer.bias.data(), &bias);
    }
    if (status != xnn_status_success) return status;
    return xnn_define_fully_connected(subgraph_, layer.output_min, layer.output_max, input, filter,
                                      bias, output, 0);
  }

  xnn_status Depthwise(const FlatLayer& layer, std::uint32_t input, std::uint32_t output) {
    std::uint32_t filter = XNN_INVALID_VALUE_ID;
    std::uint32_t bias = XNN_INVALID_VALUE_ID;
    xnn_status status = Weights({1, layer.kernel_height, layer.kernel_width, layer.output_channels},
                                layer.filter.data(), &filter);
    if (status == xnn_status_success && !layer.bias.empty()) {
      status = Weights({layer.output_channels}, layer.bias.data(), &bias);
    }
    if (status != xnn_status_success) return status;
    return xnn_define_depthwise_convolution_2d(
        subgraph_, layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left,
        layer.kernel_height, layer.kernel_width, layer.stride_height, layer.stride_width,
        /*dilation_height=*/1, /*dilation_width=*/1, layer.depth_multiplier, layer.input_channels,
        layer.output_min, layer.output_max, input, filter, bias, output, 0);
  }

  const FlatModel& model_;
  const std::vector<FlatShape>& shapes_;
  const float* zero_bias_;
  xnn_subgraph_t subgraph_;
  std::vector<std::uint32_t> ids_;  // XNNPACK value id per flat value id
};

std::size_t Elements(const FlatShape& shape) {
  return std::size_t{shape.height} * shape.width * shape.channels;
}

std::size_t WidestUnbiasedConvolution(const FlatModel& model) {
  std::size_t widest = 0;
  for (const FlatLayer& layer : model.layers) {
    if (layer.op == FlatOp::kConv2d && layer.bias.empty()) {
      widest = std::max<std::size_t>(widest, layer.output_channels);
    }
  }
  return widest;
}

}  // namespace

core::StatusOr<XnnpackThreadpool> MakeXnnpackThreadpool(int num_threads) {
  if (num_threads < 0) return absl::InvalidArgumentError("XNNPACK threads must be >= 0");
  const std::size_t threads = num_threads > 0
                                  ? static_cast<std::size_t>(num_threads)
                                  : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  pthreadpool_t pool = pthreadpool_create(threads);
  if (pool == nullptr) {
    return absl::ResourceExhaustedError(
        absl::StrCat("cannot start a thread pool of ", threads, " threads for XNNPACK"));
  }
  return XnnpackThreadpool(pool, pthreadpool_destroy);
}

void XnnpackGraph::RuntimeDeleter::operator()(xnn_runtime* runtime) const {
  xnn_delete_runtime(runtime);
}

XnnpackGraph::~XnnpackGraph() = default;

core::StatusOr<std::unique_ptr<XnnpackGraph>> XnnpackGraph::Create(
    std::shared_ptr<const FlatModel> model, std::uint32_t height, std::uint32_t width,
    XnnpackThreadpool threadpool) {
  if (model == nullptr) return absl::InvalidArgumentError("XNNPACK graph needs a model");
  PMF_RETURN_IF_ERROR(InitializeXnnpack());
  PMF_ASSIGN_OR_RETURN(const std::vector<FlatShape> shapes, InferFlatShapes(*model, height, width));
  auto graph = std::unique_ptr<XnnpackGraph>(new XnnpackGraph());
  graph->model_ = std::move(model);
  graph->threadpool_ = std::move(threadpool);
  PMF_RETURN_IF_ERROR(graph->Build(shapes));
  return graph;
}

core::Status XnnpackGraph::Build(const std::vector<FlatShape>& shapes) {
  xnn_subgraph_t raw_subgraph = nullptr;
  const auto external_ids = static_cast<std::uint32_t>(1 + model_->outputs.size());
  PMF_RETURN_IF_ERROR(
      FromXnn(xnn_create_subgraph(external_ids, 0, &raw_subgraph), "subgraph creation"));
  const Subgraph subgraph(raw_subgraph);
  zero_bias_.assign(WidestUnbiasedConvolution(*model_), 0.0f);
  SubgraphBuilder builder(*model_, shapes, zero_bias_.data(), subgraph.get());
  PMF_RETURN_IF_ERROR(builder.Build());
  input_shape_ = shapes[kFlatInputValue];
  input_.assign(Elements(input_shape_) + kExtraFloats, 0.0f);
  std::vector<xnn_external_value> externals = {{0, input_.data()}};
  for (std::size_t k = 0; k < model_->outputs.size(); ++k) {
    output_shapes_.push_back(shapes[model_->outputs[k].value]);
    outputs_.emplace_back(Elements(output_shapes_.back()) + kExtraFloats, 0.0f);
  }
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    externals.push_back({static_cast<std::uint32_t>(1 + k), outputs_[k].data()});
  }
  PMF_ASSIGN_OR_RETURN(pooled_runtime_,
                       CreateRuntime(subgraph.get(), threadpool_.get(), externals));
  if (pthreadpool_get_threads_count(threadpool_.get()) > 1) {
    PMF_ASSIGN_OR_RETURN(caller_runtime_, CreateRuntime(subgraph.get(), nullptr, externals));
  }
  return absl::OkStatus();
}

core::StatusOr<XnnpackGraph::Runtime> XnnpackGraph::CreateRuntime(
    xnn_subgraph* subgraph, pthreadpool* threadpool,
    const std::vector<xnn_external_value>& externals) {
  xnn_runtime_t raw_runtime = nullptr;
  PMF_RETURN_IF_ERROR(
      FromXnn(xnn_create_runtime_v2(subgraph, threadpool, kRuntimeFlags, &raw_runtime),
              "runtime creation"));
  Runtime runtime(raw_runtime);
  PMF_RETURN_IF_ERROR(FromXnn(xnn_setup_runtime(runtime.get(), externals.size(), externals.data()),
                              "runtime setup"));
  return runtime;
}

core::Status XnnpackGraph::Invoke() {
  // Another frame in flight holds the other core: see concurrent_work.h.
  // Not recorded: a caller run beside another frame is no measure of the
  // caller alone.
  if (caller_runtime_ == nullptr || ConcurrentWork::Now() > 1) return InvokeOnCaller();
  const PoolOrCaller::Mode mode = threading_.Next();
  const auto start = std::chrono::steady_clock::now();
  const xnn_status status = xnn_invoke_runtime(
      (mode == PoolOrCaller::Mode::kPool ? pooled_runtime_ : caller_runtime_).get());
  threading_.Record(
      mode,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return FromXnn(status, "inference");
}

core::Status XnnpackGraph::InvokeOnCaller() {
  // Without a caller-only runtime the pool has one thread: the caller's.
  xnn_runtime* runtime = caller_runtime_ != nullptr ? caller_runtime_.get() : pooled_runtime_.get();
  return FromXnn(xnn_invoke_runtime(runtime), "inference");
}

}  // namespace pmf::nn
