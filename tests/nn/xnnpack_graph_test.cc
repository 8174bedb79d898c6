// What XNNPACK does with each op of the flat file, on small hand-built
// networks against direct loops of TensorFlow's semantics: asymmetric pads
// (TF SAME with stride 2 puts the extra row/column at the end), OHWI and
// depthwise-multiplier layouts, clamps, and the bilinear resize's half-pixel
// centres (TF half_pixel_centers=True; no XNNPACK flag, see xnnpack_graph.cc);
// and, for dlib's face ResNet, its pools, fully connected layer and the zero
// pads that make its residual adds of unequal shapes equal; for MediaPipe's
// face mesh, PReLU's per-channel slopes.
#include "pmf/nn/xnnpack_graph.h"
#include "pmf/nn/split_wide_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "flat_layers.h"

namespace pmf::nn {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// float32 sums of at most 27 products of values below 1: rounding only.
constexpr float kTolerance = 1e-5f;

using Tensor = std::vector<float>;  // NHWC, batch 1

Tensor Random(std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  Tensor values(count);
  for (float& v : values) v = uniform(rng);
  return values;
}

FlatLayer Convolution(FlatOp op, std::uint32_t in, std::uint32_t out, std::uint32_t kernel,
                      std::uint32_t stride, std::array<std::uint32_t, 4> pads_trbl,
                      std::uint32_t multiplier = 1) {
  FlatLayer layer;
  layer.op = op;
  layer.inputs = {kFlatInputValue, kFlatUnusedValue};
  layer.input_channels = in;
  layer.output_channels = out;
  layer.kernel_height = layer.kernel_width = kernel;
  layer.stride_height = layer.stride_width = stride;
  layer.pad_top = pads_trbl[0];
  layer.pad_right = pads_trbl[1];
  layer.pad_bottom = pads_trbl[2];
  layer.pad_left = pads_trbl[3];
  layer.depth_multiplier = multiplier;
  layer.output_min = -kInf;
  layer.output_max = kInf;
  const std::size_t window = std::size_t{kernel} * kernel;
  layer.filter = Random(op == FlatOp::kConv2d ? window * out * in : window * out, 1);
  return layer;
}

// Direct loop over TF's convolution with explicit pads, filter layouts as the file's.
Tensor ReferenceConvolution(const Tensor& input, FlatShape in, const FlatLayer& layer,
                            FlatShape out) {
  Tensor result(std::size_t{out.height} * out.width * out.channels);
  const bool depthwise = layer.op == FlatOp::kDepthwiseConv2d;
  const int kh = static_cast<int>(layer.kernel_height);
  const int kw = static_cast<int>(layer.kernel_width);
  for (std::uint32_t oy = 0; oy < out.height; ++oy) {
    for (std::uint32_t ox = 0; ox < out.width; ++ox) {
      for (std::uint32_t oc = 0; oc < out.channels; ++oc) {
        double sum = layer.bias.empty() ? 0.0 : layer.bias[oc];
        for (int ky = 0; ky < kh; ++ky) {
          for (int kx = 0; kx < kw; ++kx) {
            const int iy =
                static_cast<int>(oy * layer.stride_height) + ky - static_cast<int>(layer.pad_top);
            const int ix =
                static_cast<int>(ox * layer.stride_width) + kx - static_cast<int>(layer.pad_left);
            if (iy < 0 || ix < 0 || iy >= static_cast<int>(in.height) ||
                ix >= static_cast<int>(in.width)) {
              continue;  // implicit zero padding
            }
            const float* pixel = &input[(std::size_t(iy) * in.width + ix) * in.channels];
            if (depthwise) {
              sum += pixel[oc / layer.depth_multiplier] *
                     layer.filter[(ky * kw + kx) * out.channels + oc];
            } else {
              for (std::uint32_t ic = 0; ic < in.channels; ++ic) {
                sum += pixel[ic] * layer.filter[((oc * kh + ky) * kw + kx) * in.channels + ic];
              }
            }
          }
        }
        result[(std::size_t{oy} * out.width + ox) * out.channels + oc] =
            std::clamp(static_cast<float>(sum), layer.output_min, layer.output_max);
      }
    }
  }
  return result;
}

// TF ResizeBilinear, half_pixel_centers=True: source = (dst + 0.5) / factor - 0.5,
// neighbours clamped to the image.
Tensor ReferenceResize(const Tensor& input, FlatShape in, std::uint32_t factor) {
  const FlatShape out{in.height * factor, in.width * factor, in.channels};
  Tensor result(std::size_t{out.height} * out.width * out.channels);
  auto taps = [factor](std::uint32_t dst, std::uint32_t size, int* lo, int* hi, float* t) {
    const float src = (static_cast<float>(dst) + 0.5f) / static_cast<float>(factor) - 0.5f;
    const float floor_src = std::floor(src);
    *lo = std::max(static_cast<int>(floor_src), 0);
    *hi = std::min(static_cast<int>(std::ceil(src)), static_cast<int>(size) - 1);
    *t = src - floor_src;
  };
  for (std::uint32_t y = 0; y < out.height; ++y) {
    int y0, y1;
    float ty;
    taps(y, in.height, &y0, &y1, &ty);
    for (std::uint32_t x = 0; x < out.width; ++x) {
      int x0, x1;
      float tx;
      taps(x, in.width, &x0, &x1, &tx);
      for (std::uint32_t c = 0; c < in.channels; ++c) {
        auto at = [&](int yy, int xx) {
          return input[(std::size_t(yy) * in.width + xx) * in.channels + c];
        };
        const float top = at(y0, x0) + (at(y0, x1) - at(y0, x0)) * tx;
        const float bottom = at(y1, x0) + (at(y1, x1) - at(y1, x0)) * tx;
        result[(std::size_t{y} * out.width + x) * out.channels + c] = top + (bottom - top) * ty;
      }
    }
  }
  return result;
}

// Max or average over each window of an unpadded pool (dlib's pools with a
// stride above 1 have no pads); windows that would pass the edge do not exist.
Tensor ReferencePool(const Tensor& input, FlatShape in, const FlatLayer& layer, FlatShape out) {
  Tensor result(std::size_t{out.height} * out.width * out.channels);
  const bool max = layer.op == FlatOp::kMaxPool;
  for (std::uint32_t oy = 0; oy < out.height; ++oy) {
    for (std::uint32_t ox = 0; ox < out.width; ++ox) {
      for (std::uint32_t c = 0; c < out.channels; ++c) {
        double sum = 0.0;
        float largest = -kInf;
        for (std::uint32_t ky = 0; ky < layer.kernel_height; ++ky) {
          for (std::uint32_t kx = 0; kx < layer.kernel_width; ++kx) {
            const std::size_t iy = oy * layer.stride_height + ky;
            const std::size_t ix = ox * layer.stride_width + kx;
            const float v = input[(iy * in.width + ix) * in.channels + c];
            sum += v;
            largest = std::max(largest, v);
          }
        }
        const float value =
            max ? largest : static_cast<float>(sum / (layer.kernel_height * layer.kernel_width));
        result[(std::size_t{oy} * out.width + ox) * out.channels + c] =
            std::clamp(value, layer.output_min, layer.output_max);
      }
    }
  }
  return result;
}

// Mean of each channel over the whole image.
Tensor ReferenceGlobalAverage(const Tensor& input, FlatShape in) {
  Tensor result(in.channels);
  const std::size_t pixels = std::size_t{in.height} * in.width;
  for (std::uint32_t c = 0; c < in.channels; ++c) {
    double sum = 0.0;
    for (std::size_t p = 0; p < pixels; ++p) sum += input[p * in.channels + c];
    result[c] = static_cast<float>(sum / static_cast<double>(pixels));
  }
  return result;
}

// bias + filter x input, filter [out, in] row-major.
Tensor ReferenceFullyConnected(const Tensor& input, const FlatLayer& layer) {
  Tensor result(layer.output_channels);
  for (std::uint32_t o = 0; o < layer.output_channels; ++o) {
    double sum = layer.bias.empty() ? 0.0 : layer.bias[o];
    for (std::uint32_t i = 0; i < layer.input_channels; ++i) {
      sum += layer.filter[std::size_t{o} * layer.input_channels + i] * input[i];
    }
    result[o] = std::clamp(static_cast<float>(sum), layer.output_min, layer.output_max);
  }
  return result;
}

// The input copied into zeros of the padded shape, shifted by the top and left
// pads; the new channels follow the input's in each pixel (NHWC).
Tensor ReferenceZeroPad(const Tensor& input, FlatShape in, const FlatLayer& layer) {
  const FlatShape out{in.height + layer.pad_top + layer.pad_bottom,
                      in.width + layer.pad_left + layer.pad_right, layer.output_channels};
  Tensor result(std::size_t{out.height} * out.width * out.channels, 0.0f);
  for (std::uint32_t y = 0; y < in.height; ++y) {
    for (std::uint32_t x = 0; x < in.width; ++x) {
      for (std::uint32_t c = 0; c < in.channels; ++c) {
        result[(std::size_t{y + layer.pad_top} * out.width + x + layer.pad_left) * out.channels +
               c] = input[(std::size_t{y} * in.width + x) * in.channels + c];
      }
    }
  }
  return result;
}

// Runs a one-input model and returns output k.
Tensor RunModel(const FlatModel& model, FlatShape in, const Tensor& input, std::size_t k = 0,
                const XnnpackGraphOptions& options = {}) {
  auto pool = MakeXnnpackThreadpool(2);
  EXPECT_TRUE(pool.ok()) << pool.status();
  auto graph = XnnpackGraph::Create(std::make_shared<const FlatModel>(model), in.height, in.width,
                                    *pool, options);
  EXPECT_TRUE(graph.ok()) << graph.status();
  if (!graph.ok()) return {};
  std::copy(input.begin(), input.end(), (*graph)->input());
  const auto status = (*graph)->Invoke();
  EXPECT_TRUE(status.ok()) << status;
  const FlatShape& shape = (*graph)->output_shape(k);
  const float* out = (*graph)->output(k);
  return Tensor(out, out + std::size_t{shape.height} * shape.width * shape.channels);
}

void ExpectNear(const Tensor& got, const Tensor& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_NEAR(got[i], want[i], kTolerance) << "element " << i;
  }
}

FlatModel SingleLayer(std::uint32_t input_channels, FlatLayer layer) {
  FlatModel model;
  model.input_channels = input_channels;
  model.outputs = {{"out", 1, layer.output_channels}};
  model.layers = {std::move(layer)};
  return model;
}

TEST(XnnpackGraphTest, StrideTwoConvolutionPadsAtTheEndLikeTfSame) {
  FlatLayer conv = Convolution(FlatOp::kConv2d, 3, 4, 3, 2, /*pads_trbl=*/{0, 1, 1, 0});
  conv.bias = {0.5f, -0.5f, 0.25f, 0.0f};
  conv.output_min = 0.0f;  // Relu6
  conv.output_max = 6.0f;
  const FlatShape in{6, 8, 3};
  const Tensor input = Random(6 * 8 * 3, 2);
  const Tensor got = RunModel(SingleLayer(3, conv), in, input);
  ExpectNear(got, ReferenceConvolution(input, in, conv, {3, 4, 4}));
}

TEST(XnnpackGraphTest, ConvolutionWithoutBiasGetsZeros) {
  const FlatLayer conv = Convolution(FlatOp::kConv2d, 3, 5, 1, 1, {0, 0, 0, 0});
  const FlatShape in{4, 4, 3};
  const Tensor input = Random(4 * 4 * 3, 3);
  ExpectNear(RunModel(SingleLayer(3, conv), in, input),
             ReferenceConvolution(input, in, conv, {4, 4, 5}));
}

TEST(XnnpackGraphTest, DepthwiseMultiplierOrdersChannelsAsTf) {
  FlatLayer depthwise =
      Convolution(FlatOp::kDepthwiseConv2d, 3, 6, 3, 2, {0, 1, 1, 0}, /*multiplier=*/2);
  depthwise.output_min = 0.0f;  // Relu
  const FlatShape in{8, 6, 3};
  const Tensor input = Random(8 * 6 * 3, 4);
  ExpectNear(RunModel(SingleLayer(3, depthwise), in, input),
             ReferenceConvolution(input, in, depthwise, {4, 3, 6}));
}

TEST(XnnpackGraphTest, ResizeUsesHalfPixelCentres) {
  const FlatLayer resize = testing::ResizeLayer(2, kFlatInputValue, /*factor=*/2);
  const FlatShape in{3, 5, 2};
  const Tensor input = Random(3 * 5 * 2, 5);
  const Tensor got = RunModel(SingleLayer(2, resize), in, input);
  ExpectNear(got, ReferenceResize(input, in, 2));
  // By hand on channel 0 of the first row: output x = 1 samples source
  // x = 0.25, a quarter of the way from pixel 0 to pixel 1 (TF1's legacy
  // sampling would take 0.5; align_corners 0.25 * 4 / 9).
  EXPECT_NEAR(got[1 * 2], input[0] + 0.25f * (input[2] - input[0]), kTolerance);
}

TEST(XnnpackGraphTest, OutputsCanFeedLaterLayersAndAddAndSigmoidWork) {
  FlatModel model;
  model.input_channels = 2;
  FlatLayer conv = Convolution(FlatOp::kConv2d, 2, 2, 1, 1, {0, 0, 0, 0});
  conv.bias = {0.1f, -0.1f};
  const FlatLayer add = testing::ElementwiseLayer(FlatOp::kAdd, 2, /*input=*/1, /*second_input=*/1);
  const FlatLayer sigmoid = testing::ElementwiseLayer(FlatOp::kSigmoid, 2, /*input=*/2);
  model.layers = {conv, add, sigmoid};
  model.outputs = {{"sigmoid", 3, 2}, {"conv", 1, 2}};
  const FlatShape in{2, 3, 2};
  const Tensor input = Random(2 * 3 * 2, 6);
  const Tensor conv_out = ReferenceConvolution(input, in, conv, {2, 3, 2});
  Tensor want(conv_out.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    want[i] = 1.0f / (1.0f + std::exp(-2 * conv_out[i]));
  ExpectNear(RunModel(model, in, input, 0), want);
  ExpectNear(RunModel(model, in, input, 1), conv_out);
}

TEST(XnnpackGraphTest, MaxPoolDropsWhatNoWindowReachesLikeDlib) {
  // 3x3 windows every 2 px reach rows 0..6 of 8 and columns 0..8 of 10:
  // 3x4 out, the last row and column unread (dlib's max_pool<3,3,2,2>).
  const FlatLayer pool = testing::PoolLayer(FlatOp::kMaxPool, 3, kFlatInputValue, 3, 2);
  const FlatShape in{8, 10, 3};
  Tensor input = Random(8 * 10 * 3, 7);
  // Larger than any other value: a window that read one would return it.
  for (std::uint32_t x = 0; x < in.width; ++x) input[(7 * in.width + x) * 3] = 10.0f;
  for (std::uint32_t y = 0; y < in.height; ++y) input[(y * in.width + 9) * 3 + 1] = 10.0f;
  const Tensor got = RunModel(SingleLayer(3, pool), in, input);
  ExpectNear(got, ReferencePool(input, in, pool, {3, 4, 3}));
  EXPECT_LT(*std::max_element(got.begin(), got.end()), 1.0f);
}

TEST(XnnpackGraphTest, AveragePoolOnAnOddSizeDropsTheLastRowAndColumn) {
  FlatLayer pool = testing::PoolLayer(FlatOp::kAveragePool, 3, kFlatInputValue, 2, 2);
  pool.output_min = 0.0f;  // the clamp applies to the average
  const FlatShape in{7, 7, 3};
  const Tensor input = Random(7 * 7 * 3, 8);
  ExpectNear(RunModel(SingleLayer(3, pool), in, input), ReferencePool(input, in, pool, {3, 3, 3}));
}

TEST(XnnpackGraphTest, GlobalAveragePoolAveragesEachChannel) {
  const FlatLayer pool = testing::ElementwiseLayer(FlatOp::kGlobalAveragePool, 4, kFlatInputValue);
  const FlatShape in{4, 6, 4};
  const Tensor input = Random(4 * 6 * 4, 9);
  ExpectNear(RunModel(SingleLayer(4, pool), in, input), ReferenceGlobalAverage(input, in));
}

TEST(XnnpackGraphTest, FullyConnectedReadsTheFilterAsOutputsByInputs) {
  // 6 -> 5 is not square: a transposed filter would not even line up.
  const FlatLayer fc = testing::FullyConnectedLayer(6, 5, kFlatInputValue, Random(5 * 6, 10),
                                                    /*bias=*/Random(5, 11));
  const Tensor input = Random(6, 12);
  ExpectNear(RunModel(SingleLayer(6, fc), {1, 1, 6}, input), ReferenceFullyConnected(input, fc));
}

TEST(XnnpackGraphTest, FullyConnectedWithoutBiasAddsNothing) {
  const FlatLayer fc = testing::FullyConnectedLayer(6, 5, kFlatInputValue, Random(5 * 6, 13));
  const Tensor input = Random(6, 14);
  ExpectNear(RunModel(SingleLayer(6, fc), {1, 1, 6}, input), ReferenceFullyConnected(input, fc));
}

TEST(XnnpackGraphTest, ZeroPadAddsRowsColumnsAndChannelsAtTheEnd) {
  const FlatLayer pad = testing::ZeroPadLayer(2, 5, kFlatInputValue, /*pads_trbl=*/{0, 1, 1, 0});
  const FlatShape in{3, 4, 2};
  const Tensor input = Random(3 * 4 * 2, 15);
  const Tensor got = RunModel(SingleLayer(2, pad), in, input);
  ExpectNear(got, ReferenceZeroPad(input, in, pad));
  // By hand: pixel (y, x) of the 4x5x5 output keeps the input's first two
  // channels in place; the extra channels, last row and last column are zeros.
  for (std::uint32_t y = 0; y < 4; ++y) {
    for (std::uint32_t x = 0; x < 5; ++x) {
      for (std::uint32_t c = 0; c < 5; ++c) {
        const float want = y < 3 && x < 4 && c < 2 ? input[(std::size_t{y} * 4 + x) * 2 + c] : 0.0f;
        ASSERT_EQ(got[(std::size_t{y} * 5 + x) * 5 + c], want) << y << "," << x << "," << c;
      }
    }
  }
}

TEST(XnnpackGraphTest, ResidualDownBlockAddsTopLeftAlignedLikeDlib) {
  // dlib's ResNet "residual down": the 3x3 stride-2 convolution (no pads)
  // makes 8x8x2 into 3x3x4, the 2x2 average pool of the skip 4x4x2. dlib's
  // add_prev sums them index-aligned from the top-left with zeros where one
  // is missing; the flat model spells that as two zero pads and an add.
  FlatModel model;
  model.input_channels = 2;
  FlatLayer conv = Convolution(FlatOp::kConv2d, 2, 4, 3, 2, {0, 0, 0, 0});
  conv.bias = {0.1f, -0.2f, 0.3f, -0.4f};
  const FlatLayer skip = testing::PoolLayer(FlatOp::kAveragePool, 2, kFlatInputValue, 2, 2);
  const FlatLayer pad_conv = testing::ZeroPadLayer(4, 4, /*input=*/1, {0, 1, 1, 0});
  const FlatLayer pad_skip = testing::ZeroPadLayer(2, 4, /*input=*/2, {0, 0, 0, 0});
  const FlatLayer add = testing::ElementwiseLayer(FlatOp::kAdd, 4, /*input=*/3, /*second_input=*/4);
  model.layers = {conv, skip, pad_conv, pad_skip, add};
  model.outputs = {{"out", 5, 4}};
  const FlatShape in{8, 8, 2};
  const Tensor input = Random(8 * 8 * 2, 16);
  const Tensor conv_out = ReferenceConvolution(input, in, conv, {3, 3, 4});
  const Tensor skip_out = ReferencePool(input, in, skip, {4, 4, 2});
  Tensor want(4 * 4 * 4);
  for (std::size_t y = 0; y < 4; ++y) {
    for (std::size_t x = 0; x < 4; ++x) {
      for (std::size_t c = 0; c < 4; ++c) {
        const float a = y < 3 && x < 3 ? conv_out[(y * 3 + x) * 4 + c] : 0.0f;
        const float b = c < 2 ? skip_out[(y * 4 + x) * 2 + c] : 0.0f;
        want[(y * 4 + x) * 4 + c] = a + b;
      }
    }
  }
  ExpectNear(RunModel(model, in, input), want);
}

// x where x >= 0, else slope[c] * x (TF's Prelu, per channel c).
Tensor ReferencePRelu(const Tensor& input, const std::vector<float>& slopes) {
  Tensor result(input.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    const float x = input[i];
    result[i] = x >= 0.0f ? x : slopes[i % slopes.size()] * x;
  }
  return result;
}

TEST(XnnpackGraphTest, PReluScalesNegativesByTheirChannelsSlope) {
  // The face mesh's pair: a convolution, then PReLU on its output. Slopes
  // differ per channel (0 = Relu, 1 = identity, 2.5 a slope steeper than 1) so
  // a slope taken from the wrong channel shows.
  FlatModel model;
  model.input_channels = 3;
  FlatLayer conv = Convolution(FlatOp::kConv2d, 3, 4, 3, 1, {1, 1, 1, 1});
  conv.bias = {0.1f, -0.1f, 0.2f, -0.2f};
  const std::vector<float> slopes = {0.25f, 0.0f, 1.0f, 2.5f};
  model.layers = {conv, testing::PReluLayer(/*input=*/1, slopes)};
  model.outputs = {{"out", 2, 4}};
  const FlatShape in{5, 6, 3};
  const Tensor input = Random(5 * 6 * 3, 17);
  const Tensor conv_out = ReferenceConvolution(input, in, conv, {5, 6, 4});
  const Tensor got = RunModel(model, in, input);
  ExpectNear(got, ReferencePRelu(conv_out, slopes));
  // By hand: channel 1 (slope 0) is never negative, channel 2 (slope 1) is
  // the convolution itself, and some of channel 0's outputs are negative.
  int negatives = 0;
  for (std::size_t p = 0; p < 5 * 6; ++p) {
    EXPECT_GE(got[p * 4 + 1], 0.0f);
    EXPECT_NEAR(got[p * 4 + 2], conv_out[p * 4 + 2], kTolerance);
    negatives += got[p * 4] < 0.0f;
  }
  EXPECT_GT(negatives, 0);
}

// An inverted-residual block as MoveNet's 6x8 stage has them: expand 1x1
// with ReLU6, depthwise 3x3 with ReLU6, project 1x1 linear, then the
// residual add, with biases.
FlatModel InvertedResidualBlock(std::uint32_t channels, std::uint32_t wide) {
  FlatModel model;
  model.input_channels = channels;
  FlatLayer expand = Convolution(FlatOp::kConv2d, channels, wide, 1, 1, {0, 0, 0, 0});
  expand.bias = Random(wide, 2);
  expand.output_min = 0.0f;
  expand.output_max = 6.0f;
  FlatLayer depthwise = Convolution(FlatOp::kDepthwiseConv2d, wide, wide, 3, 1, {1, 1, 1, 1});
  depthwise.inputs[0] = 1;
  depthwise.filter = Random(9 * wide, 3);
  depthwise.bias = Random(wide, 4);
  depthwise.output_min = 0.0f;
  depthwise.output_max = 6.0f;
  FlatLayer project = Convolution(FlatOp::kConv2d, wide, channels, 1, 1, {0, 0, 0, 0});
  project.inputs[0] = 2;
  project.filter = Random(std::size_t{wide} * channels, 5);
  project.bias = Random(channels, 6);
  model.layers = {expand, depthwise, project,
                  testing::ElementwiseLayer(FlatOp::kAdd, channels, 3, kFlatInputValue)};
  model.outputs = {{"out", 4, channels}};
  return model;
}

TEST(XnnpackGraphTest, SplitWideBlocksGiveTheSameOutputsFromCacheSizedPieces) {
  const FlatShape in{6, 8, 64};
  const FlatModel model = InvertedResidualBlock(in.channels, /*wide=*/384);
  const Tensor input = Random(std::size_t{in.height} * in.width * in.channels, 7);
  // 384 x 64 float32 weights: 96 KiB a 1x1 layer; at most 32 KiB: 3 pieces of 128.
  const FlatModel split = SplitWideBlocks(model, /*max_weight_bytes=*/32 * 1024);
  ASSERT_EQ(split.layers.size(), 3u * 3 + 2 + 1)
      << "3 x (expand, depthwise, project), 2 adds, residual";
  EXPECT_EQ(split.layers[0].output_channels, 128u);
  EXPECT_EQ(split.layers[2].bias.size(), 64u) << "the first piece keeps the project bias";
  EXPECT_TRUE(split.layers[5].bias.empty()) << "the others add none";
  EXPECT_EQ(SplitWideBlocks(model, /*max_weight_bytes=*/96 * 1024).layers.size(),
            model.layers.size())
      << "weights within the bound stay whole";
  // The sum of 384 products in a different order: a little more than 27's rounding.
  const Tensor whole = RunModel(model, in, input);
  const Tensor pieces = RunModel(split, in, input);
  ASSERT_EQ(whole.size(), pieces.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    ASSERT_NEAR(pieces[i], whole[i], 1e-4f * std::max(1.0f, std::fabs(whole[i])))
        << "element " << i;
  }
}

// pmf's pointwise kernels (XnnpackGraphOptions::pointwise_kernels).
XnnpackGraphOptions PointwiseKernels() {
  XnnpackGraphOptions options;
  options.pointwise_kernels = true;
  return options;
}

void ExpectClose(const Tensor& got, const Tensor& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    // Sums of up to 384 products: a little more than 27's rounding.
    ASSERT_NEAR(got[i], want[i], 1e-4f * std::max(1.0f, std::fabs(want[i]))) << "element " << i;
  }
}

// Every tile shape the kernel picks by output channels (8x16, 12x32, 8x48,
// partial panels), input channels from 3 to 96, and 5x7 = 35 pixels: not a
// multiple of any tile's rows, so every tile shape has a partial last tile.
TEST(XnnpackGraphTest, PointwiseKernelsMatchTheReferenceForEveryTileShape) {
  if (!XnnpackGraph::PointwiseKernelsRun(
          SingleLayer(3, Convolution(FlatOp::kConv2d, 3, 4, 1, 1, {0, 0, 0, 0})))) {
    GTEST_SKIP() << "this CPU lacks AVX-512F";
  }
  const FlatShape in_shape{5, 7, 0};
  for (const std::uint32_t in : {3u, 24u, 96u}) {
    for (const std::uint32_t out : {1u, 2u, 17u, 24u, 40u, 64u, 96u, 144u}) {
      SCOPED_TRACE(::testing::Message() << in << " -> " << out << " channels");
      FlatLayer conv = Convolution(FlatOp::kConv2d, in, out, 1, 1, {0, 0, 0, 0});
      conv.bias = Random(out, 8);
      conv.output_min = 0.0f;  // Relu6, as MoveNet's expansions
      conv.output_max = 6.0f;
      const FlatShape shape{in_shape.height, in_shape.width, in};
      const Tensor input = Random(std::size_t{shape.height} * shape.width * in, in + out);
      const Tensor got = RunModel(SingleLayer(in, conv), shape, input, 0, PointwiseKernels());
      ExpectClose(got, ReferenceConvolution(input, shape, conv, {shape.height, shape.width, out}));
    }
  }
}

// pmf's depthwise kernel: strides 1 and 2 with TF's SAME pads (1 all round;
// 0 before and 1 after), rows narrower than its 4 pixels at a time and wider,
// a partial 16-channel block, and no bias.
TEST(XnnpackGraphTest, PointwiseKernelsRunDepthwiseLayersAsTheReference) {
  struct Case {
    std::uint32_t stride;
    std::array<std::uint32_t, 4> pads_trbl;
    FlatShape in;
    bool bias;
  };
  const Case cases[] = {{1, {1, 1, 1, 1}, {5, 11, 24}, true}, {1, {1, 1, 1, 1}, {3, 2, 40}, true},
                        {1, {1, 1, 1, 1}, {1, 1, 16}, false}, {2, {0, 1, 1, 0}, {8, 13, 24}, true},
                        {2, {0, 1, 1, 0}, {6, 4, 48}, false}, {2, {1, 1, 1, 1}, {7, 9, 17}, true}};
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "stride " << c.stride << ", " << c.in.height << "x"
                                      << c.in.width << "x" << c.in.channels);
    FlatLayer depthwise = Convolution(FlatOp::kDepthwiseConv2d, c.in.channels, c.in.channels, 3,
                                      c.stride, c.pads_trbl);
    if (c.bias) depthwise.bias = Random(c.in.channels, 10);
    depthwise.output_min = 0.0f;  // Relu6, as MoveNet's
    depthwise.output_max = 6.0f;
    const FlatModel model = SingleLayer(c.in.channels, depthwise);
    if (!XnnpackGraph::PointwiseKernelsRun(model)) GTEST_SKIP() << "this CPU lacks AVX-512F";
    const Tensor input = Random(std::size_t{c.in.height} * c.in.width * c.in.channels, 11);
    const FlatShape out{(c.in.height + c.pads_trbl[0] + c.pads_trbl[2] - 3) / c.stride + 1,
                        (c.in.width + c.pads_trbl[1] + c.pads_trbl[3] - 3) / c.stride + 1,
                        c.in.channels};
    ExpectNear(RunModel(model, c.in, input, 0, PointwiseKernels()),
               ReferenceConvolution(input, c.in, depthwise, out));
  }
}

// MoveNet's inverted-residual block at its 6x8 stage and at a 24x32 one
// (panels outermost, then pixels outermost): the residual add folded into
// the projection, the depthwise layer on XNNPACK's operator between.
TEST(XnnpackGraphTest, PointwiseKernelsRunAnInvertedResidualBlockAsXnnpacksRuntime) {
  const FlatModel model = InvertedResidualBlock(64, /*wide=*/384);
  if (!XnnpackGraph::PointwiseKernelsRun(model)) GTEST_SKIP() << "this CPU lacks AVX-512F";
  for (const FlatShape in : {FlatShape{6, 8, 64}, FlatShape{24, 32, 64}}) {
    const Tensor input = Random(std::size_t{in.height} * in.width * in.channels, 9);
    auto graph = XnnpackGraph::Create(std::make_shared<const FlatModel>(model), in.height, in.width,
                                      /*threadpool=*/nullptr, PointwiseKernels());
    ASSERT_TRUE(graph.ok()) << graph.status();
    EXPECT_EQ((*graph)->pointwise_layers(), 2u);
    ExpectClose(RunModel(model, in, input, 0, PointwiseKernels()), RunModel(model, in, input));
  }
}

// A convolution whose output is a model output and read twice by an add is
// not folded: both outputs as the reference has them.
TEST(XnnpackGraphTest, PointwiseKernelsKeepAConvolutionOutputReadElsewhere) {
  FlatModel model;
  model.input_channels = 2;
  FlatLayer conv = Convolution(FlatOp::kConv2d, 2, 2, 1, 1, {0, 0, 0, 0});
  conv.bias = {0.1f, -0.1f};
  model.layers = {conv, testing::ElementwiseLayer(FlatOp::kAdd, 2, 1, 1)};
  model.outputs = {{"add", 2, 2}, {"conv", 1, 2}};
  const FlatShape in{2, 3, 2};
  const Tensor input = Random(2 * 3 * 2, 6);
  const Tensor conv_out = ReferenceConvolution(input, in, conv, {2, 3, 2});
  Tensor twice(conv_out.size());
  for (std::size_t i = 0; i < twice.size(); ++i) twice[i] = 2 * conv_out[i];
  ExpectNear(RunModel(model, in, input, 0, PointwiseKernels()), twice);
  ExpectNear(RunModel(model, in, input, 1, PointwiseKernels()), conv_out);
}

// Ops the sequence has no operator for leave the graph on XNNPACK's runtime.
TEST(XnnpackGraphTest, PointwiseKernelsLeaveOtherModelsOnXnnpacksRuntime) {
  FlatModel model = SingleLayer(3, testing::PoolLayer(FlatOp::kMaxPool, 3, kFlatInputValue, 2, 2));
  EXPECT_FALSE(XnnpackGraph::PointwiseKernelsRun(model));
  const FlatShape in{4, 4, 3};
  auto graph = XnnpackGraph::Create(std::make_shared<const FlatModel>(model), in.height, in.width,
                                    /*threadpool=*/nullptr, PointwiseKernels());
  ASSERT_TRUE(graph.ok()) << graph.status();
  EXPECT_EQ((*graph)->pointwise_layers(), 0u);
  ASSERT_TRUE((*graph)->Invoke().ok());
}

TEST(XnnpackGraphTest, TooSmallInputIsAnError) {
  const FlatLayer conv = Convolution(FlatOp::kConv2d, 3, 4, 3, 1, {0, 0, 0, 0});
  auto pool = MakeXnnpackThreadpool(1);
  ASSERT_TRUE(pool.ok());
  const auto graph =
      XnnpackGraph::Create(std::make_shared<const FlatModel>(SingleLayer(3, conv)), 2, 2, *pool);
  EXPECT_EQ(graph.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(XnnpackGraphTest, NegativeThreadCountIsRefused) {
  EXPECT_EQ(MakeXnnpackThreadpool(-1).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pmf::nn
