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
#include "operator_sequence.h"
#include "pmf/nn/concurrent_work.h"
#include "pmf/nn/split_wide_blocks.h"
#include "subgraph_builder.h"

namespace pmf::nn {
namespace {

// Workers go back to the scheduler after each inference instead of spinning:
// on a 2-core robot a spinning worker would take the core that decoding, gRPC
// and the other stages need. Measured with pmf-bench: same pose median (8.6
// vs 8.8 ms). No FP16 or sparse hints: the network is dense float32.
constexpr std::uint32_t kRuntimeFlags = XNN_FLAG_YIELD_WORKERS;
// A probe of the pool first pings it (one empty task per thread) and goes to
// the caller when the workers take longer than this to answer. Why: with
// another process holding the other core, each of the network's ~100
// per-operator joins waits for the scheduler, and one pool run of MoveNet
// took 300-700 ms (pmf-bench --peers on the 2-core EPYC at load ~2,
// 2026-12-25), so a 2-run probe stalled a stream for over a second; the
// ping's one join costs one wait instead. 1 ms: measured here with 200
// pings 10 ms apart, a parked worker answered in 0.005 ms (median; p90 1.7
// ms with other sessions' builds at load 2.5), and with two busy loops on
// the two cores in 3-30 ms; ~100 joins at 1 ms would cost far more than the
// pool's ~3 ms edge on an idle machine.
constexpr double kPoolAnswerBudgetMs = 1.0;

core::Status InitializeXnnpack() {
  static std::once_flag once;
  static xnn_status status = xnn_status_uninitialized;
  std::call_once(once, [] { status = xnn_initialize(/*allocator=*/nullptr); });
  return FromXnn(status, "initialisation");
}

struct SubgraphDeleter {
  void operator()(xnn_subgraph* subgraph) const { xnn_delete_subgraph(subgraph); }
};
using Subgraph = std::unique_ptr<xnn_subgraph, SubgraphDeleter>;

std::size_t WidestUnbiasedConvolution(const FlatModel& model) {
  std::size_t widest = 0;
  for (const FlatLayer& layer : model.layers) {
    if (layer.op == FlatOp::kConv2d && layer.bias.empty()) {
      widest = std::max<std::size_t>(widest, layer.output_channels);
    }
  }
  return widest;
}

double PoolPingMs(pthreadpool* pool) {
  const auto start = std::chrono::steady_clock::now();
  pthreadpool_parallelize_1d(
      pool, [](void* /*context*/, std::size_t /*task*/) {}, /*context=*/nullptr,
      pthreadpool_get_threads_count(pool), /*flags=*/0);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// How long the pool's workers take to answer: a second ping when the first
// was slow. Why: a worker parked for a while sits on a halted virtual core,
// and the first ping pays for waking it: 2.7-4.4 ms on the 2-core EPYC after
// ~20 runs on the caller with nothing else running, each such ping skipping
// a probe the pool would have won (5.7 against 9.1 ms); a worker then awake
// answered in 0.05-0.08 ms. A core held by another process is slow to
// answer twice.
double PoolJoinMs(pthreadpool* pool) {
  const double first = PoolPingMs(pool);
  return first > kPoolAnswerBudgetMs ? std::min(first, PoolPingMs(pool)) : first;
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

bool XnnpackGraph::PointwiseKernelsRun(const FlatModel& model) {
  return OperatorSequence::Supports(model);
}

core::StatusOr<std::unique_ptr<XnnpackGraph>> XnnpackGraph::Create(
    std::shared_ptr<const FlatModel> model, std::uint32_t height, std::uint32_t width,
    XnnpackThreadpool threadpool) {
  return Create(std::move(model), height, width, std::move(threadpool), XnnpackGraphOptions{});
}

core::StatusOr<std::unique_ptr<XnnpackGraph>> XnnpackGraph::Create(
    std::shared_ptr<const FlatModel> model, std::uint32_t height, std::uint32_t width,
    XnnpackThreadpool threadpool, const XnnpackGraphOptions& options) {
  if (model == nullptr) return absl::InvalidArgumentError("XNNPACK graph needs a model");
  if (options.int8_ranges != nullptr) {
    if (options.expose_all_values) {
      return absl::InvalidArgumentError("XNNPACK graph: exposed values are float32 only");
    }
    if (options.int8_ranges->ranges.size() != model->layers.size() + 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("XNNPACK graph: ", options.int8_ranges->ranges.size(),
                       " value ranges for a model of ", model->layers.size() + 1, " values"));
    }
  }
  PMF_RETURN_IF_ERROR(InitializeXnnpack());
  if (options.split_weights_above_bytes > 0 && options.int8_ranges == nullptr &&
      !options.expose_all_values) {
    model = std::make_shared<const FlatModel>(
        SplitWideBlocks(*model, options.split_weights_above_bytes));
  }
  PMF_ASSIGN_OR_RETURN(const std::vector<FlatShape> shapes, InferFlatShapes(*model, height, width));
  auto graph = std::unique_ptr<XnnpackGraph>(new XnnpackGraph());
  graph->model_ = std::move(model);
  graph->threadpool_ = std::move(threadpool);
  PMF_RETURN_IF_ERROR(graph->Build(shapes, options));
  return graph;
}

core::Status XnnpackGraph::Build(const std::vector<FlatShape>& shapes,
                                 const XnnpackGraphOptions& options) {
  AllocateInputAndOutputs(shapes);
  if (options.pointwise_kernels && options.int8_ranges == nullptr && !options.expose_all_values &&
      OperatorSequence::Supports(*model_)) {
    return BuildSequence(shapes);
  }
  const SubgraphPlan plan = {
      .ranges = options.int8_ranges,
      .int8_layers = Int8Layers(*model_, shapes, options.int8_ranges, options.int8_min_stride,
                                options.int8_encoder_only),
      .expose_all_values = options.expose_all_values};
  int8_layers_ =
      static_cast<std::size_t>(std::count(plan.int8_layers.begin(), plan.int8_layers.end(), true));
  const std::size_t outputs = model_->outputs.size();
  const auto external_ids =
      static_cast<std::uint32_t>(1 + outputs + (plan.expose_all_values ? shapes.size() : 0));
  xnn_subgraph_t raw_subgraph = nullptr;
  PMF_RETURN_IF_ERROR(
      FromXnn(xnn_create_subgraph(external_ids, 0, &raw_subgraph), "subgraph creation"));
  const Subgraph subgraph(raw_subgraph);
  zero_bias_.assign(WidestUnbiasedConvolution(*model_), 0.0f);
  Int8Weights weights;
  SubgraphBuilder builder(*model_, shapes, zero_bias_.data(), plan, weights, subgraph.get());
  PMF_RETURN_IF_ERROR(builder.Build());
  int8_filters_ = std::move(weights.filters);  // moved vectors keep their buffers
  int32_biases_ = std::move(weights.biases);
  channel_scales_ = std::move(weights.scales);
  std::vector<xnn_external_value> externals = {{0, input_.data()}};
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    externals.push_back({static_cast<std::uint32_t>(1 + k), outputs_[k].data()});
  }
  if (plan.expose_all_values) ExposeAllValues(shapes, externals);
  PMF_ASSIGN_OR_RETURN(pooled_runtime_,
                       CreateRuntime(subgraph.get(), threadpool_.get(), externals));
  if (pthreadpool_get_threads_count(threadpool_.get()) > 1) {
    PMF_ASSIGN_OR_RETURN(caller_runtime_, CreateRuntime(subgraph.get(), nullptr, externals));
  }
  return absl::OkStatus();
}

// The input and output buffers both ways of running hand out, with
// XNNPACK's extra floats.
void XnnpackGraph::AllocateInputAndOutputs(const std::vector<FlatShape>& shapes) {
  input_shape_ = shapes[kFlatInputValue];
  input_.assign(Elements(input_shape_) + kExtraFloats, 0.0f);
  for (const FlatOutput& output : model_->outputs) {
    output_shapes_.push_back(shapes[output.value]);
    outputs_.emplace_back(Elements(output_shapes_.back()) + kExtraFloats, 0.0f);
  }
}

core::Status XnnpackGraph::BuildSequence(const std::vector<FlatShape>& shapes) {
  std::vector<float*> outputs;
  for (std::vector<float>& output : outputs_) outputs.push_back(output.data());
  PMF_ASSIGN_OR_RETURN(sequence_, OperatorSequence::Create(*model_, shapes, input_.data(), outputs,
                                                           threadpool_.get()));
  return absl::OkStatus();
}

std::size_t XnnpackGraph::pointwise_layers() const {
  return sequence_ != nullptr ? sequence_->pointwise_layers() : 0;
}

std::size_t XnnpackGraph::depthwise_layers() const {
  return sequence_ != nullptr ? sequence_->depthwise_layers() : 0;
}

// Buffers for every value that is neither the input nor an output, at the
// external ids SubgraphPlan gives them.
void XnnpackGraph::ExposeAllValues(const std::vector<FlatShape>& shapes,
                                   std::vector<xnn_external_value>& externals) {
  const std::size_t outputs = model_->outputs.size();
  value_views_.assign(shapes.size(), {});
  value_views_[kFlatInputValue] = {input_.data(), Elements(shapes[kFlatInputValue])};
  for (std::size_t k = 0; k < outputs; ++k) {
    value_views_[model_->outputs[k].value] = {outputs_[k].data(), Elements(output_shapes_[k])};
  }
  all_values_.resize(shapes.size());
  for (std::uint32_t v = 1; v < shapes.size(); ++v) {
    if (!value_views_[v].empty()) continue;
    all_values_[v].assign(Elements(shapes[v]) + kExtraFloats, 0.0f);
    value_views_[v] = {all_values_[v].data(), Elements(shapes[v])};
    externals.push_back({static_cast<std::uint32_t>(1 + outputs + v), all_values_[v].data()});
  }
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

bool XnnpackGraph::HasCallerMode() const {
  return sequence_ != nullptr ? pthreadpool_get_threads_count(threadpool_.get()) > 1
                              : caller_runtime_ != nullptr;
}

core::Status XnnpackGraph::RunOn(PoolOrCaller::Mode mode) {
  const bool pool = mode == PoolOrCaller::Mode::kPool && HasCallerMode();
  if (sequence_ != nullptr) return sequence_->Run(pool ? threadpool_.get() : nullptr);
  // Without a caller-only runtime the pool has one thread: the caller's.
  xnn_runtime* runtime =
      pool || caller_runtime_ == nullptr ? pooled_runtime_.get() : caller_runtime_.get();
  return FromXnn(xnn_invoke_runtime(runtime), "inference");
}

core::Status XnnpackGraph::Invoke() {
  // Another frame in flight holds the other core: see concurrent_work.h.
  // Not recorded: a caller run beside another frame is no measure of the
  // caller alone.
  if (!HasCallerMode() || ConcurrentWork::Now() > 1) return InvokeOnCaller();
  PoolOrCaller::Mode mode = threading_.Next();
  if (mode == PoolOrCaller::Mode::kPool && threading_.IsProbe(mode) &&
      PoolJoinMs(threadpool_.get()) > kPoolAnswerBudgetMs) {
    threading_.SkipProbe();
    mode = PoolOrCaller::Mode::kCaller;
  }
  const auto start = std::chrono::steady_clock::now();
  core::Status status = RunOn(mode);
  threading_.Record(
      mode,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return status;
}

core::Status XnnpackGraph::InvokeOnCaller() { return RunOn(PoolOrCaller::Mode::kCaller); }

}  // namespace pmf::nn
