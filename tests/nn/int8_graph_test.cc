// XnnpackGraph's int8 layers (XNNPACK's QS8 operators) on a small hand-built
// network: which layers go int8, that they stay close to float32 with
// ranges measured by the float32 graph itself (expose_all_values), and the
// value ranges file.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "flat_layers.h"
#include "pmf/nn/value_ranges.h"
#include "pmf/nn/xnnpack_graph.h"

namespace pmf::nn {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<float> Random(std::size_t count, unsigned seed, float lo = -1.0f, float hi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(lo, hi);
  std::vector<float> values(count);
  for (float& v : values) v = uniform(rng);
  return values;
}

FlatLayer Conv(FlatOp op, std::uint32_t input, std::uint32_t in, std::uint32_t out,
               std::uint32_t kernel, std::uint32_t stride, float clamp_max, unsigned seed) {
  FlatLayer layer;
  layer.op = op;
  layer.inputs = {input, kFlatUnusedValue};
  layer.input_channels = in;
  layer.output_channels = out;
  layer.kernel_height = layer.kernel_width = kernel;
  layer.stride_height = layer.stride_width = stride;
  // TF SAME: a 3x3 kernel pads 1 all round, or with stride 2 only at the end.
  layer.pad_bottom = layer.pad_right = (kernel - 1) / 2;
  layer.pad_top = layer.pad_left = stride == 2 ? 0 : (kernel - 1) / 2;
  layer.output_min = clamp_max == kInf ? -kInf : 0.0f;
  layer.output_max = clamp_max;
  const std::size_t window = std::size_t{kernel} * kernel;
  // Scaled like trained weights: outputs of about unit size.
  const float bound =
      std::sqrt(3.0f / static_cast<float>(window * (op == FlatOp::kConv2d ? in : 1)));
  layer.filter =
      Random(op == FlatOp::kConv2d ? window * out * in : window * out, seed, -bound, bound);
  layer.bias = Random(out, seed + 100, -0.2f, 0.2f);
  return layer;
}

// A MoveNet-like little network on 32x32x3: a stride-2 stem (kept float32
// with int8_min_stride 4), a depthwise-separable stride-2 block with a
// residual add, an upsampling back to 1/2 and a sigmoid head there.
FlatModel LittleNetwork() {
  FlatModel model;
  model.input_channels = 3;
  model.layers = {
      Conv(FlatOp::kConv2d, 0, 3, 8, 3, 2, 6.0f, 1),             // v1 16x16x8
      Conv(FlatOp::kDepthwiseConv2d, 1, 8, 8, 3, 2, 6.0f, 2),    // v2 8x8x8
      Conv(FlatOp::kConv2d, 2, 8, 16, 1, 1, kInf, 3),            // v3 8x8x16
      Conv(FlatOp::kConv2d, 3, 16, 16, 1, 1, 6.0f, 4),           // v4 8x8x16
      Conv(FlatOp::kDepthwiseConv2d, 4, 16, 16, 3, 1, 6.0f, 5),  // v5 8x8x16
      Conv(FlatOp::kConv2d, 5, 16, 16, 1, 1, kInf, 6),           // v6 8x8x16
      testing::ElementwiseLayer(FlatOp::kAdd, 16, 3, 6),         // v7 8x8x16
      testing::ResizeLayer(16, 7, 2),                            // v8 16x16x16
      Conv(FlatOp::kConv2d, 8, 16, 4, 1, 1, kInf, 7),            // v9 16x16x4
      testing::ElementwiseLayer(FlatOp::kSigmoid, 4, 9),         // v10 16x16x4
  };
  model.outputs = {{"heat", 10, 4}, {"deep", 7, 16}};
  return model;
}

struct Outputs {
  std::vector<float> heat, deep;
  std::size_t int8_layers = 0;
};

Outputs RunGraph(const std::shared_ptr<const FlatModel>& model, const std::vector<float>& input,
                 const XnnpackGraphOptions& options) {
  auto graph = XnnpackGraph::Create(model, 32, 32, /*threadpool=*/nullptr, options);
  EXPECT_TRUE(graph.ok()) << graph.status();
  if (!graph.ok()) return {};
  std::copy(input.begin(), input.end(), (*graph)->input());
  EXPECT_TRUE((*graph)->InvokeOnCaller().ok());
  Outputs run;
  run.heat.assign((*graph)->output(0), (*graph)->output(0) + 16 * 16 * 4);
  run.deep.assign((*graph)->output(1), (*graph)->output(1) + 8 * 8 * 16);
  run.int8_layers = (*graph)->int8_layers();
  return run;
}

ValueRanges Calibrate(const std::shared_ptr<const FlatModel>& model,
                      const std::vector<std::vector<float>>& inputs) {
  XnnpackGraphOptions options;
  options.expose_all_values = true;
  auto graph = XnnpackGraph::Create(model, 32, 32, nullptr, options);
  EXPECT_TRUE(graph.ok()) << graph.status();
  ValueRanges ranges;
  for (const auto& input : inputs) {
    std::copy(input.begin(), input.end(), (*graph)->input());
    EXPECT_TRUE((*graph)->InvokeOnCaller().ok());
    WidenRanges((*graph)->values(), ranges);
  }
  return ranges;
}

float MaxDifference(const std::vector<float>& a, const std::vector<float>& b) {
  float worst = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
  return worst;
}

TEST(Int8GraphTest, ExposedValuesAreTheInputTheOutputsAndEveryLayer) {
  const auto model = std::make_shared<const FlatModel>(LittleNetwork());
  const std::vector<float> input = Random(32 * 32 * 3, 9);
  XnnpackGraphOptions options;
  options.expose_all_values = true;
  auto graph = XnnpackGraph::Create(model, 32, 32, nullptr, options);
  ASSERT_TRUE(graph.ok()) << graph.status();
  std::copy(input.begin(), input.end(), (*graph)->input());
  ASSERT_TRUE((*graph)->InvokeOnCaller().ok());
  const auto& values = (*graph)->values();
  ASSERT_EQ(values.size(), model->layers.size() + 1);
  EXPECT_EQ(values[0][5], input[5]);
  EXPECT_EQ(values[10].data(), (*graph)->output(0));
  EXPECT_EQ(values[2].size(), 8u * 8 * 8);
  // Relu6 layers stay in 0..6.
  const auto [lo, hi] = std::minmax_element(values[2].begin(), values[2].end());
  EXPECT_GE(*lo, 0.0f);
  EXPECT_LE(*hi, 6.0f);
}

TEST(Int8GraphTest, LayersAtTheMinimumStrideAndDeeperRunInt8) {
  const auto model = std::make_shared<const FlatModel>(LittleNetwork());
  const std::vector<float> input = Random(32 * 32 * 3, 10);
  const ValueRanges ranges = Calibrate(model, {input});
  XnnpackGraphOptions options;
  options.int8_ranges = &ranges;
  options.int8_encoder_only = false;
  options.int8_min_stride = 4;  // v2..v7 are 8x8 of 32x32: layers 1..6
  EXPECT_EQ(RunGraph(model, input, options).int8_layers, 6u);
  options.int8_min_stride = 2;  // every layer
  EXPECT_EQ(RunGraph(model, input, options).int8_layers, model->layers.size());
  // The decoder starts at the add (layer 6) the upsampling reads.
  options.int8_encoder_only = true;
  EXPECT_EQ(RunGraph(model, input, options).int8_layers, 6u);  // layers 0..5
  options.int8_min_stride = 4;
  EXPECT_EQ(RunGraph(model, input, options).int8_layers, 5u);  // layers 1..5
  EXPECT_EQ(RunGraph(model, input, XnnpackGraphOptions{}).int8_layers, 0u);
}

TEST(Int8GraphTest, Int8OutputsStayCloseToFloat32OnImagesOfTheCalibrationKind) {
  const auto model = std::make_shared<const FlatModel>(LittleNetwork());
  std::vector<std::vector<float>> calibration;
  for (unsigned seed = 20; seed < 24; ++seed) calibration.push_back(Random(32 * 32 * 3, seed));
  const ValueRanges ranges = Calibrate(model, calibration);
  const std::vector<float> input = Random(32 * 32 * 3, 30);  // not calibrated on
  const Outputs fp32 = RunGraph(model, input, XnnpackGraphOptions{});
  for (const std::uint32_t stride : {4u, 2u}) {
    XnnpackGraphOptions options;
    options.int8_ranges = &ranges;
    options.int8_min_stride = stride;
    options.int8_encoder_only = false;  // the upsampling and sigmoid in int8 too
    const Outputs int8 = RunGraph(model, input, options);
    const auto [lo, hi] = std::minmax_element(fp32.deep.begin(), fp32.deep.end());
    // About 6 quantization steps of 1/255 of the range after 6 int8 layers;
    // the sigmoid head's output step is 1/256.
    EXPECT_LT(MaxDifference(int8.deep, fp32.deep), 0.025f * (*hi - *lo)) << "stride " << stride;
    EXPECT_LT(MaxDifference(int8.heat, fp32.heat), 0.03f) << "stride " << stride;
    EXPECT_GT(MaxDifference(int8.deep, fp32.deep), 0.0f) << "int8 really ran";
  }
}

TEST(Int8GraphTest, RangesOfAnotherModelAreRefused) {
  const auto model = std::make_shared<const FlatModel>(LittleNetwork());
  ValueRanges ranges;
  ranges.ranges.resize(3);
  XnnpackGraphOptions options;
  options.int8_ranges = &ranges;
  const auto graph = XnnpackGraph::Create(model, 32, 32, nullptr, options);
  EXPECT_EQ(graph.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ValueRangesTest, FileRoundTripsAndMustMatchTheModel) {
  ValueRanges ranges;
  ranges.ranges = {{-1.0f, 1.0f}, {0.0f, 6.0f}, {-0.123456789f, 3.5e-3f}};
  const auto parsed = ParseValueRanges(SerializeValueRanges(ranges));
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->ranges.size(), 3u);
  EXPECT_EQ(parsed->ranges[2].min, ranges.ranges[2].min);
  EXPECT_EQ(parsed->ranges[2].max, ranges.ranges[2].max);

  const auto path = std::filesystem::temp_directory_path() / "pmf_value_ranges_test.ranges";
  ASSERT_TRUE(SaveValueRanges(ranges, path).ok());
  FlatModel two_layers;
  two_layers.layers.resize(2);
  EXPECT_TRUE(LoadValueRanges(path, two_layers).ok());
  two_layers.layers.resize(5);
  EXPECT_EQ(LoadValueRanges(path, two_layers).status().code(),
            absl::StatusCode::kFailedPrecondition);
  std::filesystem::remove(path);
  EXPECT_EQ(LoadValueRanges(path, two_layers).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(ValueRangesTest, DamagedTextIsRefused) {
  EXPECT_FALSE(ParseValueRanges("pmf-value-ranges 1 2\n0 1\n").ok());  // one range short
  EXPECT_FALSE(ParseValueRanges("pmf-value-ranges 1 1\n2 1\n").ok());  // min > max
  EXPECT_FALSE(ParseValueRanges("something else 1 1\n0 1\n").ok());
}

}  // namespace
}  // namespace pmf::nn
