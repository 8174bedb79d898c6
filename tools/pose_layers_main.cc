// pmf-pose-layers: the float32 pose network layer by layer (docs/pose-network.md).
//
//   pmf-pose-layers [--runs N] [--threads N] [--csv] [--prefix K] [--split BYTES] [--pointwise]
//
// Each of MoveNet's layers is compiled alone, as a one-layer XNNPACK graph
// whose input and output are external buffers, and timed on its own: min and
// median [ms] of N runs (default 200) after 5 warm-up runs. An add reads its
// one input twice (the same work as two inputs of that shape). Then the whole
// graph on the same thread count, for the sum's overhead against it, and with
// --prefix K the first K layers as one graph (where, in the network, the
// layers cost more together than alone: activations and weights no longer
// warm in the caches); --split BYTES: then the whole graph unsplit and with
// XnnpackGraphOptions::split_weights_above_bytes, run by run in turn;
// --pointwise: every layer and graph with XnnpackGraphOptions::
// pointwise_kernels (1x1 layers on pmf's kernel), and then the whole graph
// on XNNPACK's runtime and on pmf's kernels, run by run in turn. The input
// is random in [-1, 1]: a layer's time does not depend on its values.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pmf/core/paths.h"
#include "pmf/nn/flat_model.h"
#include "pmf/nn/xnnpack_graph.h"

namespace {

using pmf::nn::FlatLayer;
using pmf::nn::FlatModel;
using pmf::nn::FlatOp;
using pmf::nn::FlatShape;

// MoveNetConfig's default input.
constexpr std::uint32_t kHeight = 192;
constexpr std::uint32_t kWidth = 256;
constexpr int kWarmUpRuns = 5;

const char* OpName(const FlatLayer& layer) {
  switch (layer.op) {
    case FlatOp::kConv2d:
      return layer.kernel_height == 1 && layer.kernel_width == 1 ? "conv1x1" : "conv";
    case FlatOp::kDepthwiseConv2d:
      return "dwconv";
    case FlatOp::kAdd:
      return "add";
    case FlatOp::kResizeBilinear:
      return "resize";
    case FlatOp::kSigmoid:
      return "sigmoid";
    default:
      return "other";
  }
}

// Layer `layer` alone, reading value 0 (of its first input's shape).
FlatModel OneLayerModel(const FlatLayer& layer, std::uint32_t input_channels) {
  FlatModel model;
  model.input_channels = input_channels;
  FlatLayer alone = layer;
  alone.inputs = {pmf::nn::kFlatInputValue,
                  layer.op == FlatOp::kAdd ? pmf::nn::kFlatInputValue : pmf::nn::kFlatUnusedValue};
  model.layers.push_back(std::move(alone));
  model.outputs.push_back({"out", 1, layer.output_channels});
  return model;
}

struct Timing {
  double min_ms = 0, median_ms = 0;
};

Timing TimeGraph(pmf::nn::XnnpackGraph& graph, int runs, bool caller_only) {
  std::vector<double> ms;
  for (int i = 0; i < runs + kWarmUpRuns; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto status = caller_only ? graph.InvokeOnCaller() : graph.Invoke();
    const double elapsed =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!status.ok()) std::fprintf(stderr, "pmf-pose-layers: %s\n", status.ToString().c_str());
    if (i >= kWarmUpRuns) ms.push_back(elapsed);
  }
  std::sort(ms.begin(), ms.end());
  return {ms.front(), ms[ms.size() / 2]};
}

void FillRandom(float* data, std::size_t count) {
  std::mt19937 random(23);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (std::size_t i = 0; i < count; ++i) data[i] = uniform(random);
}

double Gflop(const FlatLayer& layer, const FlatShape& out) {
  const double pixels = static_cast<double>(out.height) * out.width;
  if (layer.op == FlatOp::kConv2d) {
    return 2e-9 * pixels * out.channels * layer.kernel_height * layer.kernel_width *
           layer.input_channels;
  }
  if (layer.op == FlatOp::kDepthwiseConv2d) {
    return 2e-9 * pixels * out.channels * layer.kernel_height * layer.kernel_width;
  }
  return 1e-9 * pixels * out.channels;
}

// The whole graph built two ways, run by run in turn (one machine moment
// for both): min and median of each and the median of the run pairs' ratios.
int CompareGraphs(const std::shared_ptr<const FlatModel>& model,
                  const pmf::nn::XnnpackThreadpool& pool, int runs, bool caller_only,
                  const pmf::nn::XnnpackGraphOptions& options, const char* what, bool csv) {
  auto before = pmf::nn::XnnpackGraph::Create(model, kHeight, kWidth, pool);
  auto after = pmf::nn::XnnpackGraph::Create(model, kHeight, kWidth, pool, options);
  if (!before.ok() || !after.ok()) {
    std::fprintf(stderr, "pmf-pose-layers: %s\n",
                 (before.ok() ? after.status() : before.status()).ToString().c_str());
    return 1;
  }
  const std::size_t count = std::size_t{kHeight} * kWidth * model->input_channels;
  FillRandom((*before)->input(), count);
  FillRandom((*after)->input(), count);
  std::vector<double> before_ms, after_ms, ratios;
  for (int i = 0; i < runs + kWarmUpRuns; ++i) {
    const Timing a = TimeGraph(**before, 1, caller_only);
    const Timing b = TimeGraph(**after, 1, caller_only);
    if (i < kWarmUpRuns) continue;
    before_ms.push_back(a.min_ms);
    after_ms.push_back(b.min_ms);
    ratios.push_back(b.min_ms / a.min_ms);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "%s%s (%zu layers on pmf's pointwise kernel), interleaved with XNNPACK's runtime: "
      "XNNPACK min %.3f median %.3f ms, %s min %.3f median %.3f ms, %s/XNNPACK median of pairs "
      "%.3f\n",
      csv ? "# " : "", what, (*after)->pointwise_layers(),
      *std::min_element(before_ms.begin(), before_ms.end()), median(before_ms), what,
      *std::min_element(after_ms.begin(), after_ms.end()), median(after_ms), what, median(ratios));
  return 0;
}

// Layers 0..count-1 of `model`, the last one's output the only output.
FlatModel PrefixModel(const FlatModel& model, std::size_t count) {
  FlatModel prefix;
  prefix.input_channels = model.input_channels;
  prefix.layers.assign(model.layers.begin(), model.layers.begin() + count);
  prefix.outputs.push_back(
      {"out", static_cast<std::uint32_t>(count), prefix.layers.back().output_channels});
  return prefix;
}

int Run(int runs, int threads, bool csv, std::size_t prefix, std::size_t split, bool pointwise) {
  pmf::nn::XnnpackGraphOptions layer_options;
  layer_options.pointwise_kernels = pointwise;
  const std::string path = (pmf::core::ModelsDir() / "movenet_multipose_lightning.xnn").string();
  auto loaded = pmf::nn::LoadFlatModel(path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "pmf-pose-layers: %s\n", loaded.status().ToString().c_str());
    return 1;
  }
  auto model = std::make_shared<const FlatModel>(std::move(*loaded));
  auto shapes = pmf::nn::InferFlatShapes(*model, kHeight, kWidth);
  auto pool = pmf::nn::MakeXnnpackThreadpool(threads);
  if (!shapes.ok() || !pool.ok()) {
    std::fprintf(stderr, "pmf-pose-layers: %s\n",
                 (shapes.ok() ? pool.status() : shapes.status()).ToString().c_str());
    return 1;
  }
  const bool caller_only = threads == 1;
  std::printf(csv ? "layer,op,kernel,stride,in,out,gflop,min_ms,median_ms\n"
                  : "layer op       k s  input        output        GFLOP   min[ms] median[ms]\n");
  double sum_min = 0, sum_median = 0;
  for (std::size_t i = 0; i < model->layers.size(); ++i) {
    const FlatLayer& layer = model->layers[i];
    const FlatShape& in = (*shapes)[layer.inputs[0]];
    const FlatShape& out = (*shapes)[i + 1];
    auto alone = std::make_shared<const FlatModel>(OneLayerModel(layer, in.channels));
    auto graph = pmf::nn::XnnpackGraph::Create(alone, in.height, in.width, *pool, layer_options);
    if (!graph.ok()) {
      std::fprintf(stderr, "pmf-pose-layers: layer %zu: %s\n", i,
                   graph.status().ToString().c_str());
      return 1;
    }
    FillRandom((*graph)->input(), std::size_t{in.height} * in.width * in.channels);
    const Timing t = TimeGraph(**graph, runs, caller_only);
    sum_min += t.min_ms;
    sum_median += t.median_ms;
    const char* format = csv ? "%zu,%s,%u,%u,%ux%ux%u,%ux%ux%u,%.4f,%.4f,%.4f\n"
                             : "%5zu %-8s %u %u  %3ux%3ux%-4u %3ux%3ux%-4u %.4f  %.4f  %.4f\n";
    std::printf(format, i, OpName(layer), layer.kernel_height, layer.stride_height, in.height,
                in.width, in.channels, out.height, out.width, out.channels, Gflop(layer, out),
                t.min_ms, t.median_ms);
  }
  if (prefix > 0 && prefix <= model->layers.size()) {
    auto head = pmf::nn::XnnpackGraph::Create(
        std::make_shared<const FlatModel>(PrefixModel(*model, prefix)), kHeight, kWidth, *pool,
        layer_options);
    if (!head.ok()) {
      std::fprintf(stderr, "pmf-pose-layers: %s\n", head.status().ToString().c_str());
      return 1;
    }
    FillRandom((*head)->input(), std::size_t{kHeight} * kWidth * model->input_channels);
    const Timing t = TimeGraph(**head, runs, caller_only);
    std::printf("%slayers 0-%zu as one graph: min %.3f ms, median %.3f ms\n", csv ? "# " : "",
                prefix - 1, t.min_ms, t.median_ms);
  }
  auto whole = pmf::nn::XnnpackGraph::Create(model, kHeight, kWidth, *pool, layer_options);
  if (!whole.ok()) {
    std::fprintf(stderr, "pmf-pose-layers: %s\n", whole.status().ToString().c_str());
    return 1;
  }
  FillRandom((*whole)->input(), std::size_t{kHeight} * kWidth * model->input_channels);
  const Timing t = TimeGraph(**whole, runs, caller_only);
  std::printf(
      "%s%d thread(s), %d runs: sum of layers alone min %.3f ms, median %.3f ms; whole graph "
      "min %.3f ms, median %.3f ms\n",
      csv ? "# " : "", threads, runs, sum_min, sum_median, t.min_ms, t.median_ms);
  if (split > 0) {
    pmf::nn::XnnpackGraphOptions options;
    options.split_weights_above_bytes = split;
    if (CompareGraphs(model, *pool, runs, caller_only, options, "split", csv) != 0) return 1;
  }
  if (pointwise) {
    pmf::nn::XnnpackGraphOptions options;
    options.pointwise_kernels = true;
    if (CompareGraphs(model, *pool, runs, caller_only, options, "pointwise", csv) != 0) return 1;
    options.split_weights_above_bytes = split > 0 ? split : std::size_t{512} << 10;
    if (CompareGraphs(model, *pool, runs, caller_only, options, "pointwise+split", csv) != 0) {
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 200, threads = 1;
  bool csv = false;
  std::size_t prefix = 0, split = 0;
  bool pointwise = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--runs" && has_value) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--threads" && has_value) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--prefix" && has_value) {
      prefix = static_cast<std::size_t>(std::max(0, std::atoi(argv[++i])));
    } else if (arg == "--split" && has_value) {
      split = static_cast<std::size_t>(std::max(0, std::atoi(argv[++i])));
    } else if (arg == "--pointwise") {
      pointwise = true;
    } else if (arg == "--csv") {
      csv = true;
    } else {
      std::fprintf(
          stderr,
          "usage: pmf-pose-layers [--runs N] [--threads N] [--csv] [--prefix K] [--split BYTES] "
          "[--pointwise]\n");
      return 2;
    }
  }
  return Run(runs, threads, csv, prefix, split, pointwise);
}
