#include "operator_sequence.h"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include <pthreadpool.h>
#include <xnnpack.h>

#include "absl/strings/str_cat.h"
#include "layer_kinds.h"
#include "subgraph_builder.h"

namespace pmf::nn {
namespace {

// Buffers start on a cache line.
constexpr std::size_t kAlignFloats = 64 / sizeof(float);
// Every operator runs with denormals flushed, as XNNPACK's runtime runs them.
constexpr std::uint32_t kRunFlags = PTHREADPOOL_FLAG_DISABLE_DENORMALS;

bool SequenceOp(FlatOp op) {
  return op == FlatOp::kConv2d || op == FlatOp::kDepthwiseConv2d || op == FlatOp::kAdd ||
         op == FlatOp::kResizeBilinear || op == FlatOp::kSigmoid;
}

// The add after pointwise layer i that can be folded into it: it reads layer
// i's output (read by nothing else) and another value. Its index, or 0.
std::size_t FoldableAdd(const FlatModel& model, const std::vector<int>& readers, std::size_t i) {
  const FlatLayer& conv = model.layers[i];
  const auto value = static_cast<std::uint32_t>(i + 1);
  if (!IsPointwise(conv) || !IsLinear(conv) || i + 1 >= model.layers.size()) return 0;
  const FlatLayer& add = model.layers[i + 1];
  if (add.op != FlatOp::kAdd || readers[value] != 1) return 0;
  const bool reads = add.inputs[0] == value || add.inputs[1] == value;
  if (!reads || add.inputs[0] == add.inputs[1]) return 0;
  return i + 1;
}

// Offsets in one arena for values live over [first, last] step ranges, so
// that values live at once never share floats: largest first, each at the
// lowest offset clear of those already placed and live with it.
struct Lifetime {
  std::size_t floats = 0;  // 0: not in the arena
  std::size_t first = 0, last = 0;
};

std::vector<std::size_t> PlanArena(const std::vector<Lifetime>& values, std::size_t* total) {
  std::vector<std::size_t> order;
  for (std::size_t v = 0; v < values.size(); ++v) {
    if (values[v].floats > 0) order.push_back(v);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return values[a].floats > values[b].floats;
  });
  std::vector<std::size_t> offsets(values.size(), 0);
  std::vector<std::size_t> placed;
  *total = 0;
  for (const std::size_t v : order) {
    std::vector<std::pair<std::size_t, std::size_t>> taken;  // [begin, end) of live neighbours
    for (const std::size_t p : placed) {
      if (values[p].first <= values[v].last && values[v].first <= values[p].last) {
        taken.emplace_back(offsets[p], offsets[p] + values[p].floats);
      }
    }
    std::sort(taken.begin(), taken.end());
    std::size_t offset = 0;
    for (const auto& [begin, end] : taken) {
      if (offset + values[v].floats <= begin) break;
      offset = std::max(offset, end);
    }
    offsets[v] = offset;
    *total = std::max(*total, offset + values[v].floats);
    placed.push_back(v);
  }
  return offsets;
}

// An XNNPACK operator for `layer`, set up on its buffers (`second`: an add's
// other input); *op is set whenever creation succeeded, also when the setup
// then failed. `pool` sizes its tiles.
xnn_status CreateOperator(const FlatLayer& layer, const FlatShape& in, const FlatShape& out,
                          const float* input, const float* second, float* output, pthreadpool* pool,
                          xnn_operator_t* op) {
  xnn_status status = xnn_status_invalid_parameter;
  switch (layer.op) {
    case FlatOp::kConv2d:
    case FlatOp::kDepthwiseConv2d: {
      const bool depthwise = layer.op == FlatOp::kDepthwiseConv2d;
      status = xnn_create_convolution2d_nhwc_f32(
          layer.pad_top, layer.pad_right, layer.pad_bottom, layer.pad_left, layer.kernel_height,
          layer.kernel_width, layer.stride_height, layer.stride_width,
          /*dilation_height=*/1, /*dilation_width=*/1,
          /*groups=*/depthwise ? layer.input_channels : 1,
          /*group_input_channels=*/depthwise ? 1 : layer.input_channels,
          /*group_output_channels=*/depthwise ? layer.depth_multiplier : layer.output_channels,
          /*input_channel_stride=*/layer.input_channels,
          /*output_channel_stride=*/layer.output_channels, layer.filter.data(),
          layer.bias.empty() ? nullptr : layer.bias.data(), layer.output_min, layer.output_max,
          depthwise ? XNN_FLAG_DEPTHWISE_CONVOLUTION : 0, op);
      if (status != xnn_status_success) return status;
      return xnn_setup_convolution2d_nhwc_f32(*op, 1, in.height, in.width, input, output, pool);
    }
    case FlatOp::kAdd: {
      status = xnn_create_add_nd_f32(layer.output_min, layer.output_max, 0, op);
      if (status != xnn_status_success) return status;
      const std::array<std::size_t, 4> dims = {1, out.height, out.width, out.channels};
      return xnn_setup_add_nd_f32(*op, dims.size(), dims.data(), dims.size(), dims.data(), input,
                                  second, output, pool);
    }
    case FlatOp::kResizeBilinear:
      // No flag = half-pixel centres, as SubgraphBuilder defines the node.
      status =
          xnn_create_resize_bilinear2d_nhwc_f32(out.channels, out.channels, out.channels, 0, op);
      if (status != xnn_status_success) return status;
      return xnn_setup_resize_bilinear2d_nhwc_f32(*op, 1, in.height, in.width, out.height,
                                                  out.width, input, output, pool);
    case FlatOp::kSigmoid:
      status = xnn_create_sigmoid_nc_f32(out.channels, out.channels, out.channels, 0, op);
      if (status != xnn_status_success) return status;
      return xnn_setup_sigmoid_nc_f32(*op, std::size_t{out.height} * out.width, input, output,
                                      pool);
    default:
      return status;
  }
}

void NoTask(void* /*context*/, std::size_t /*task*/) {}

}  // namespace

void OperatorSequence::OperatorDeleter::operator()(xnn_operator* op) const {
  xnn_delete_operator(op);
}

OperatorSequence::~OperatorSequence() = default;

bool OperatorSequence::Supports(const FlatModel& model) {
  if (!PointwiseConvolution::CpuSupported()) return false;
  return std::all_of(model.layers.begin(), model.layers.end(),
                     [](const FlatLayer& layer) { return SequenceOp(layer.op); });
}

core::StatusOr<std::unique_ptr<OperatorSequence>> OperatorSequence::Create(
    const FlatModel& model, const std::vector<FlatShape>& shapes, const float* input,
    const std::vector<float*>& outputs, pthreadpool* pool) {
  if (!Supports(model)) {
    return absl::FailedPreconditionError(
        "pmf's pointwise kernels need AVX-512F and a model of convolutions, adds, resizes and "
        "sigmoids");
  }
  if (outputs.size() != model.outputs.size() || shapes.size() != model.layers.size() + 1) {
    return absl::InvalidArgumentError("operator sequence: outputs or shapes do not fit the model");
  }
  auto sequence = std::unique_ptr<OperatorSequence>(new OperatorSequence());
  PMF_RETURN_IF_ERROR(sequence->Build(model, shapes, input, outputs, pool));
  return sequence;
}

core::Status OperatorSequence::Build(const FlatModel& model, const std::vector<FlatShape>& shapes,
                                     const float* input, const std::vector<float*>& outputs,
                                     pthreadpool* pool) {
  const std::vector<int> readers = Readers(model);
  const std::size_t layers = model.layers.size();
  // Which layers run (a folded add runs inside the convolution before it),
  // and where each value lives.
  std::vector<std::size_t> folded(layers, 0);
  std::vector<Lifetime> lifetimes(layers + 1);
  std::vector<float*> external(layers + 1, nullptr);
  for (std::size_t k = 0; k < outputs.size(); ++k) external[model.outputs[k].value] = outputs[k];
  for (std::size_t i = 0; i < layers; ++i) {
    folded[i] = FoldableAdd(model, readers, i);
    const std::size_t produced = folded[i] != 0 ? folded[i] + 1 : i + 1;
    Lifetime& life = lifetimes[produced];
    life.first = life.last = i;
    if (external[produced] == nullptr) life.floats = Elements(shapes[produced]) + kExtraFloats;
    life.floats = (life.floats + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
    const std::size_t end = folded[i] != 0 ? folded[i] : i;
    for (std::size_t j = i; j <= end; ++j) {
      for (const std::uint32_t v : model.layers[j].inputs) {
        if (v != kFlatUnusedValue && v != i + 1) {
          lifetimes[v].last = std::max(lifetimes[v].last, end);
        }
      }
    }
    if (folded[i] != 0) i = folded[i];
  }
  lifetimes[kFlatInputValue].floats = 0;
  std::size_t arena_floats = 0;
  const std::vector<std::size_t> offsets = PlanArena(lifetimes, &arena_floats);
  arena_.assign(arena_floats, 0.0f);
  auto buffer = [&](std::uint32_t value) -> float* {
    if (value == kFlatInputValue) return const_cast<float*>(input);
    if (external[value] != nullptr) return external[value];
    return arena_.data() + offsets[value];
  };

  for (std::size_t i = 0; i < layers; ++i) {
    const FlatLayer& layer = model.layers[i];
    const FlatShape& in = shapes[layer.inputs[0]];
    const FlatShape& out = shapes[i + 1];
    Step step;
    step.layer = i;
    step.input = buffer(layer.inputs[0]);
    step.output = buffer(static_cast<std::uint32_t>(i + 1));
    if (IsPointwise(layer)) {
      float lo = layer.output_min, hi = layer.output_max;
      if (folded[i] != 0) {
        const FlatLayer& add = model.layers[folded[i]];
        const std::uint32_t other = add.inputs[0] == i + 1 ? add.inputs[1] : add.inputs[0];
        step.residual = buffer(other);
        step.output = buffer(static_cast<std::uint32_t>(folded[i] + 1));
        lo = add.output_min, hi = add.output_max;
        ++folded_adds_;
      }
      step.pixels = std::size_t{out.height} * out.width;
      step.pointwise = std::make_unique<PointwiseConvolution>(layer, lo, hi);
      ++pointwise_layers_;
      steps_.push_back(std::move(step));
      if (folded[i] != 0) i = folded[i];
      continue;
    }
    if (DepthwiseConvolution::Handles(layer)) {
      step.depthwise = std::make_unique<DepthwiseConvolution>(layer, in, out);
      ++depthwise_layers_;
      steps_.push_back(std::move(step));
      continue;
    }
    xnn_operator_t op = nullptr;  // Create checked that every op is one it has
    const xnn_status status =
        CreateOperator(layer, in, out, step.input,
                       layer.inputs[1] == kFlatUnusedValue ? nullptr : buffer(layer.inputs[1]),
                       step.output, pool, &op);
    step.op.reset(op);  // also when the setup failed
    PMF_RETURN_IF_ERROR(FromXnn(status, absl::StrCat("layer ", i)));
    steps_.push_back(std::move(step));
  }
  return absl::OkStatus();
}

core::Status OperatorSequence::Run(pthreadpool* pool) {
  for (const Step& step : steps_) {
    if (step.pointwise != nullptr) {
      step.pointwise->Run(step.input, step.residual, step.output, step.pixels, pool, kRunFlags);
      continue;
    }
    if (step.depthwise != nullptr) {
      step.depthwise->Run(step.input, step.output, pool, kRunFlags);
      continue;
    }
    const xnn_status status = xnn_run_operator(step.op.get(), pool);
    if (status != xnn_status_success) {
      return FromXnn(status, absl::StrCat("inference, layer ", step.layer));
    }
  }
  // The workers spun between the steps; now they go back to the scheduler,
  // as XnnpackGraph's runtimes do after an inference (XNN_FLAG_YIELD_WORKERS).
  if (pool != nullptr) {
    pthreadpool_parallelize_1d(pool, &NoTask, nullptr, pthreadpool_get_threads_count(pool),
                               PTHREADPOOL_FLAG_YIELD_WORKERS);
  }
  return absl::OkStatus();
}

}  // namespace pmf::nn
