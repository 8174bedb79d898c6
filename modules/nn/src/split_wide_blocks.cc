#include "pmf/nn/split_wide_blocks.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "layer_kinds.h"

namespace pmf::nn {
namespace {

constexpr std::uint32_t kChannelTile = 16;

// A chain starting at layer `first`: expand, optional depthwise, project.
struct Chain {
  std::size_t expand, depthwise, project;  // depthwise == expand: none
  std::uint32_t pieces;
};

std::optional<Chain> ChainAt(const FlatModel& model, const std::vector<int>& readers,
                             std::size_t first, std::size_t max_weight_bytes) {
  const FlatLayer& expand = model.layers[first];
  if (!IsPointwise(expand) || readers[first + 1] != 1 || first + 1 >= model.layers.size()) {
    return std::nullopt;
  }
  std::size_t next = first + 1;
  std::size_t depthwise = first;
  const FlatLayer* after = &model.layers[next];
  if (after->op == FlatOp::kDepthwiseConv2d && after->depth_multiplier == 1 &&
      after->inputs[0] == first + 1 && readers[next + 1] == 1 && next + 1 < model.layers.size()) {
    depthwise = next++;
    after = &model.layers[next];
  }
  if (!IsPointwise(*after) || !IsLinear(*after) || after->inputs[0] != next) return std::nullopt;
  const std::size_t wide = expand.output_channels;
  const std::size_t bytes =
      sizeof(float) * wide * std::max(expand.input_channels, after->output_channels);
  if (bytes <= max_weight_bytes) return std::nullopt;
  for (std::uint32_t pieces = 2; pieces * kChannelTile <= wide; ++pieces) {
    if (wide % (pieces * kChannelTile) == 0 && bytes / pieces <= max_weight_bytes) {
      return Chain{first, depthwise, next, pieces};
    }
  }
  return std::nullopt;
}

// Each piece's weights are built in a vector of their own size and moved in:
// a copy of the layer whose filter is then assign()ed a slice keeps the whole
// filter's capacity, and every piece held the whole layer's memory (+44 MB
// resident a graph at 512 KiB pieces: /proc/self/status VmRSS after
// XnnpackGraph::Create, 2026-12-25).

// Channels [begin, begin + count) of an OHWI filter's output (its rows).
FlatLayer OutputSlice(const FlatLayer& layer, std::uint32_t begin, std::uint32_t count,
                      std::uint32_t input) {
  FlatLayer piece = layer;
  piece.inputs = {input, kFlatUnusedValue};
  piece.output_channels = count;
  const std::size_t row = layer.filter.size() / layer.output_channels;
  piece.filter = std::vector<float>(layer.filter.begin() + begin * row,
                                    layer.filter.begin() + (begin + count) * row);
  if (!layer.bias.empty()) {
    piece.bias = std::vector<float>(layer.bias.begin() + begin, layer.bias.begin() + begin + count);
  }
  return piece;
}

// Channels [begin, begin + count) of a depthwise [1, kh, kw, C] filter.
FlatLayer DepthwiseSlice(const FlatLayer& layer, std::uint32_t begin, std::uint32_t count,
                         std::uint32_t input) {
  FlatLayer piece = layer;
  piece.inputs = {input, kFlatUnusedValue};
  piece.input_channels = piece.output_channels = count;
  const std::size_t taps = layer.filter.size() / layer.output_channels;
  std::vector<float> filter;
  filter.reserve(taps * count);
  for (std::size_t t = 0; t < taps; ++t) {
    const auto tap = layer.filter.begin() + t * layer.output_channels + begin;
    filter.insert(filter.end(), tap, tap + count);
  }
  piece.filter = std::move(filter);
  if (!layer.bias.empty()) {
    piece.bias = std::vector<float>(layer.bias.begin() + begin, layer.bias.begin() + begin + count);
  }
  return piece;
}

// Input channels [begin, begin + count) of an OHWI 1x1 filter (its columns);
// the bias on the first piece only.
FlatLayer InputSlice(const FlatLayer& layer, std::uint32_t begin, std::uint32_t count,
                     std::uint32_t input) {
  FlatLayer piece = layer;
  piece.inputs = {input, kFlatUnusedValue};
  piece.input_channels = count;
  std::vector<float> filter;
  filter.reserve(static_cast<std::size_t>(layer.output_channels) * count);
  for (std::size_t o = 0; o < layer.output_channels; ++o) {
    const auto row = layer.filter.begin() + o * layer.input_channels + begin;
    filter.insert(filter.end(), row, row + count);
  }
  piece.filter = std::move(filter);
  if (begin != 0) piece.bias = {};
  return piece;
}

}  // namespace

FlatModel SplitWideBlocks(const FlatModel& model, std::size_t max_weight_bytes) {
  const std::vector<int> readers = Readers(model);
  FlatModel split;
  split.input_channels = model.input_channels;
  std::vector<std::uint32_t> renamed(model.layers.size() + 1, kFlatUnusedValue);
  renamed[kFlatInputValue] = kFlatInputValue;
  auto push = [&](FlatLayer layer) {
    split.layers.push_back(std::move(layer));
    return static_cast<std::uint32_t>(split.layers.size());  // its value id
  };
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    const std::optional<Chain> chain = ChainAt(model, readers, i, max_weight_bytes);
    if (!chain.has_value()) {
      FlatLayer layer = model.layers[i];
      for (std::uint32_t& input : layer.inputs) {
        if (input != kFlatUnusedValue) input = renamed[input];
      }
      renamed[i + 1] = push(std::move(layer));
      continue;
    }
    const FlatLayer& expand = model.layers[chain->expand];
    const FlatLayer& project = model.layers[chain->project];
    const std::uint32_t width = expand.output_channels / chain->pieces;
    const std::uint32_t source = renamed[expand.inputs[0]];
    std::uint32_t sum = kFlatUnusedValue;
    for (std::uint32_t p = 0; p < chain->pieces; ++p) {
      std::uint32_t value = push(OutputSlice(expand, p * width, width, source));
      if (chain->depthwise != chain->expand) {
        value = push(DepthwiseSlice(model.layers[chain->depthwise], p * width, width, value));
      }
      value = push(InputSlice(project, p * width, width, value));
      if (sum == kFlatUnusedValue) {
        sum = value;
        continue;
      }
      FlatLayer add;
      add.op = FlatOp::kAdd;
      add.inputs = {sum, value};
      add.input_channels = add.output_channels = project.output_channels;
      add.output_min = project.output_min;
      add.output_max = project.output_max;
      sum = push(std::move(add));
    }
    renamed[chain->project + 1] = sum;
    i = chain->project;
  }
  for (FlatOutput output : model.outputs) {
    output.value = renamed[output.value];
    split.outputs.push_back(std::move(output));
  }
  return split;
}

}  // namespace pmf::nn
