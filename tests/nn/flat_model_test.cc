// The flat XNNPACK model file: what a valid file holds, and that every kind
// of damage is refused with a message (and, from disk, with the setup command).
#include "pmf/nn/flat_model.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include "flat_layers.h"

namespace pmf::nn {
namespace {

using ::testing::HasSubstr;

constexpr float kInf = std::numeric_limits<float>::infinity();

// input (3 ch) -> 3x3 stride-2 conv to 4 ch, Relu6 (TF SAME: pads at the end)
// -> depthwise 3x3 x2 multiplier, no bias -> add(itself) -> resize x2 -> sigmoid.
FlatModel TinyModel() {
  FlatModel model;
  model.input_channels = 3;
  FlatLayer conv;
  conv.op = FlatOp::kConv2d;
  conv.inputs = {kFlatInputValue, kFlatUnusedValue};
  conv.input_channels = 3;
  conv.output_channels = 4;
  conv.kernel_height = conv.kernel_width = 3;
  conv.stride_height = conv.stride_width = 2;
  conv.pad_right = conv.pad_bottom = 1;
  conv.output_min = 0.0f;
  conv.output_max = 6.0f;
  conv.filter.resize(4 * 3 * 3 * 3);
  for (std::size_t i = 0; i < conv.filter.size(); ++i) conv.filter[i] = 0.01f * i;
  conv.bias = {0.1f, 0.2f, 0.3f, 0.4f};
  FlatLayer depthwise;
  depthwise.op = FlatOp::kDepthwiseConv2d;
  depthwise.inputs = {1, kFlatUnusedValue};
  depthwise.input_channels = 4;
  depthwise.output_channels = 8;
  depthwise.depth_multiplier = 2;
  depthwise.kernel_height = depthwise.kernel_width = 3;
  depthwise.pad_top = depthwise.pad_right = depthwise.pad_bottom = depthwise.pad_left = 1;
  depthwise.output_min = -kInf;
  depthwise.output_max = kInf;
  depthwise.filter.assign(3 * 3 * 8, 0.5f);
  const FlatLayer add = testing::ElementwiseLayer(FlatOp::kAdd, 8, /*input=*/2, /*second_input=*/2);
  const FlatLayer resize = testing::ResizeLayer(8, /*input=*/3, /*factor=*/2);
  const FlatLayer sigmoid = testing::ElementwiseLayer(FlatOp::kSigmoid, 8, /*input=*/4);
  model.layers = {conv, depthwise, add, resize, sigmoid};
  model.outputs = {{"out", 5, 8}, {"features", 1, 4}};
  return model;
}

// The ops dlib's face ResNet needs: input (3 ch) -> 3x3 stride-2 max pool ->
// 2x2 stride-2 average pool -> zero pad (1 px bottom/right, 3 -> 5 ch) ->
// global average pool -> fully connected 5 -> 2 with bias.
FlatModel PoolingModel() {
  FlatModel model;
  model.input_channels = 3;
  std::vector<float> filter(2 * 5);
  for (std::size_t i = 0; i < filter.size(); ++i) filter[i] = 0.1f * i - 0.5f;
  model.layers = {
      testing::PoolLayer(FlatOp::kMaxPool, 3, kFlatInputValue, /*kernel=*/3, /*stride=*/2),
      testing::PoolLayer(FlatOp::kAveragePool, 3, /*input=*/1, /*kernel=*/2, /*stride=*/2),
      testing::ZeroPadLayer(3, 5, /*input=*/2, /*pads_trbl=*/{0, 1, 1, 0}),
      testing::ElementwiseLayer(FlatOp::kGlobalAveragePool, 5, /*input=*/3),
      testing::FullyConnectedLayer(5, 2, /*input=*/4, filter, /*bias=*/{0.25f, -0.25f}),
  };
  model.outputs = {{"embedding", 5, 2}};
  return model;
}

std::string WriteTemp(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(FlatModelTest, RoundTripsThroughTheFileFormat) {
  const FlatModel model = TinyModel();
  const auto parsed = ParseFlatModel(SerializeFlatModel(model));
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->layers.size(), 5u);
  EXPECT_EQ(parsed->input_channels, 3u);
  EXPECT_EQ(parsed->layers[0].filter, model.layers[0].filter);
  EXPECT_EQ(parsed->layers[0].bias, model.layers[0].bias);
  EXPECT_EQ(parsed->layers[0].pad_bottom, 1u);
  EXPECT_EQ(parsed->layers[0].pad_top, 0u);
  EXPECT_EQ(parsed->layers[0].output_max, 6.0f);
  EXPECT_TRUE(parsed->layers[1].bias.empty());
  EXPECT_EQ(parsed->layers[1].depth_multiplier, 2u);
  EXPECT_EQ(parsed->layers[1].output_min, -kInf);
  EXPECT_EQ(parsed->layers[2].inputs[1], 2u);
  ASSERT_EQ(parsed->outputs.size(), 2u);
  EXPECT_EQ(parsed->outputs[1].name, "features");
  EXPECT_EQ(parsed->outputs[1].value, 1u);
}

TEST(FlatModelTest, ShapesFollowStridesPadsAndResize) {
  const auto shapes = InferFlatShapes(TinyModel(), /*height=*/32, /*width=*/64);
  ASSERT_TRUE(shapes.ok()) << shapes.status();
  ASSERT_EQ(shapes->size(), 6u);
  EXPECT_EQ((*shapes)[1].height, 16u);  // (32 + 0 + 1 - 3) / 2 + 1
  EXPECT_EQ((*shapes)[1].width, 32u);
  EXPECT_EQ((*shapes)[1].channels, 4u);
  EXPECT_EQ((*shapes)[2].channels, 8u);
  EXPECT_EQ((*shapes)[4].height, 32u);  // resize x2
  EXPECT_EQ((*shapes)[5].width, 64u);
}

TEST(FlatModelTest, InputSmallerThanAKernelIsRefused) {
  FlatModel model = TinyModel();
  model.layers[0].pad_right = model.layers[0].pad_bottom = 0;
  EXPECT_EQ(InferFlatShapes(model, 2, 2).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FlatModelTest, BadMagicVersionAndChecksumAreRefused) {
  const std::string good = SerializeFlatModel(TinyModel());
  std::string bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_THAT(ParseFlatModel(bad_magic).status().message(), HasSubstr("magic"));
  std::string bad_version = good;
  bad_version[8] = 9;
  EXPECT_THAT(ParseFlatModel(bad_version).status().message(), HasSubstr("version 9"));
  bad_version[8] = 0;
  EXPECT_THAT(ParseFlatModel(bad_version).status().message(), HasSubstr("version 0"));
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;  // inside the weights
  EXPECT_THAT(ParseFlatModel(flipped).status().message(), HasSubstr("checksum"));
  EXPECT_THAT(ParseFlatModel(good.substr(0, good.size() - 100)).status().message(),
              HasSubstr("checksum"));
  EXPECT_EQ(ParseFlatModel("").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FlatModelTest, InconsistentLayersAreRefusedEvenWithAValidChecksum) {
  FlatModel wrong_channels = TinyModel();
  wrong_channels.layers[1].input_channels = 5;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(wrong_channels)).status().message(),
              HasSubstr("layer 1"));
  FlatModel forward_reference = TinyModel();
  forward_reference.layers[1].inputs[0] = 3;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(forward_reference)).status().message(),
              HasSubstr("topological"));
  FlatModel short_filter = TinyModel();
  short_filter.layers[0].filter.pop_back();
  EXPECT_EQ(ParseFlatModel(SerializeFlatModel(short_filter)).status().code(),
            absl::StatusCode::kInvalidArgument);
  FlatModel bad_output = TinyModel();
  bad_output.outputs[0].channels = 7;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(bad_output)).status().message(),
              HasSubstr("output out"));
  FlatModel empty_clamp = TinyModel();
  empty_clamp.layers[0].output_min = 6.0f;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(empty_clamp)).status().message(),
              HasSubstr("clamp"));
}

TEST(FlatModelTest, SizesThatWouldWrapAreRefused) {
  // kh * kw * out * in of these fits no buffer; a wrapped product would let a
  // short filter through to XNNPACK.
  FlatModel huge_kernel = TinyModel();
  huge_kernel.layers[0].kernel_height = 1u << 30;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(huge_kernel)).status().message(),
              HasSubstr("out of range"));
  FlatModel huge_channels = TinyModel();
  huge_channels.layers[0].output_channels = 1u << 31;
  EXPECT_THAT(ParseFlatModel(SerializeFlatModel(huge_channels)).status().message(),
              HasSubstr("out of range"));
}

TEST(FlatModelTest, CheckFlatModelAcceptsTheNewOps) {
  const auto status = CheckFlatModel(PoolingModel());
  EXPECT_TRUE(status.ok()) << status;
}

TEST(FlatModelTest, CheckFlatModelRefusesAWrongFilterSize) {
  // An in-memory model has no file sizes to disagree: the vector is checked.
  FlatModel model = PoolingModel();
  model.layers[4].filter.pop_back();
  const auto status = CheckFlatModel(model);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("layer 4"));
  EXPECT_THAT(status.message(), HasSubstr("filter"));
}

TEST(FlatModelTest, CheckFlatModelRefusesABiasOnAMaxPool) {
  // XNNPACK's pooling nodes take no bias: one here would be silently dropped.
  FlatModel model = PoolingModel();
  model.layers[0].bias = {1.0f, 2.0f, 3.0f};
  const auto status = CheckFlatModel(model);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("layer 0"));
  EXPECT_THAT(status.message(), HasSubstr("bias"));
}

TEST(FlatModelTest, CheckFlatModelRefusesAZeroPadThatRemovesChannels) {
  // The pad's channel count is an unsigned difference: fewer would wrap.
  FlatModel model = PoolingModel();
  model.layers[2].output_channels = 2;
  const auto status = CheckFlatModel(model);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("layer 2"));
  EXPECT_THAT(status.message(), HasSubstr("remove channels"));
}

TEST(FlatModelTest, ShapesOfTheNewOps) {
  const auto shapes = InferFlatShapes(PoolingModel(), /*height=*/17, /*width=*/20);
  ASSERT_TRUE(shapes.ok()) << shapes.status();
  ASSERT_EQ(shapes->size(), 6u);
  EXPECT_EQ((*shapes)[1].height, 8u);  // (17 - 3) / 2 + 1
  EXPECT_EQ((*shapes)[1].width, 9u);   // (20 - 3) / 2 + 1
  EXPECT_EQ((*shapes)[2].height, 4u);  // (8 - 2) / 2 + 1
  EXPECT_EQ((*shapes)[2].width, 4u);   // (9 - 2) / 2 + 1
  EXPECT_EQ((*shapes)[3].height, 5u);  // + 1 px bottom
  EXPECT_EQ((*shapes)[3].width, 5u);   // + 1 px right
  EXPECT_EQ((*shapes)[3].channels, 5u);
  EXPECT_EQ((*shapes)[4].height, 1u);
  EXPECT_EQ((*shapes)[4].width, 1u);
  EXPECT_EQ((*shapes)[4].channels, 5u);
  EXPECT_EQ((*shapes)[5].height, 1u);
  EXPECT_EQ((*shapes)[5].channels, 2u);
}

TEST(FlatModelTest, FullyConnectedAfterANonOneByOneValueIsRefusedAtShapeTime) {
  // Channel counts agree, so the model itself is valid; only the input size
  // says whether the value feeding the fully connected layer is 1x1.
  FlatModel model = PoolingModel();
  model.layers[4].inputs[0] = 3;  // the 5x5 zero pad, not the global pool
  ASSERT_TRUE(CheckFlatModel(model).ok());
  const auto shapes = InferFlatShapes(model, 17, 20);
  EXPECT_EQ(shapes.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(shapes.status().message(), HasSubstr("1x1"));
}

TEST(FlatModelTest, NewOpsRoundTripThroughTheFileFormat) {
  const FlatModel model = PoolingModel();
  const std::string bytes = SerializeFlatModel(model);
  const auto parsed = ParseFlatModel(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->layers.size(), model.layers.size());
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    EXPECT_EQ(parsed->layers[i].op, model.layers[i].op) << "layer " << i;
  }
  EXPECT_EQ(parsed->layers[0].kernel_height, 3u);
  EXPECT_EQ(parsed->layers[1].stride_width, 2u);
  EXPECT_EQ(parsed->layers[2].output_channels, 5u);
  EXPECT_EQ(parsed->layers[2].pad_right, 1u);
  EXPECT_EQ(parsed->layers[2].pad_left, 0u);
  EXPECT_EQ(parsed->layers[4].filter, model.layers[4].filter);
  EXPECT_EQ(parsed->layers[4].bias, model.layers[4].bias);
  EXPECT_TRUE(parsed->layers[3].bias.empty());
  // Every field is in the bytes: equal bytes again mean nothing changed.
  EXPECT_EQ(SerializeFlatModel(*parsed), bytes);
}

// input (2 ch) -> 1x1 convolution to 3 ch -> PReLU (the face mesh's pair).
FlatModel PReluModel() {
  FlatModel model;
  model.input_channels = 2;
  FlatLayer conv = testing::ElementwiseLayer(FlatOp::kConv2d, 2, kFlatInputValue);
  conv.output_channels = 3;
  conv.filter = {0.1f, 0.2f, 0.3f, -0.4f, -0.5f, 0.6f};
  conv.bias = {0.0f, 0.5f, -0.5f};
  model.layers = {conv, testing::PReluLayer(/*input=*/1, {0.25f, 0.0f, 2.0f})};
  model.outputs = {{"out", 2, 3}};
  return model;
}

std::uint32_t FileVersion(const std::string& bytes) {
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, sizeof(version));
  return version;
}

// The bytes with another version field and the checksum made right again, as
// a writer of that version would have produced them.
std::string WithVersion(std::string bytes, std::uint32_t version) {
  std::memcpy(bytes.data() + 8, &version, sizeof(version));
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size() - 4));
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, sizeof(crc));
  return bytes;
}

TEST(FlatModelTest, PReluRoundTripsAndMakesTheFileVersionTwo) {
  const FlatModel model = PReluModel();
  const std::string bytes = SerializeFlatModel(model);
  EXPECT_EQ(FileVersion(bytes), 2u);
  const auto parsed = ParseFlatModel(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->layers.size(), 2u);
  EXPECT_EQ(parsed->layers[1].op, FlatOp::kPRelu);
  EXPECT_EQ(parsed->layers[1].filter, model.layers[1].filter);
  EXPECT_TRUE(parsed->layers[1].bias.empty());
  EXPECT_EQ(SerializeFlatModel(*parsed), bytes);
  const auto shapes = InferFlatShapes(*parsed, 4, 5);
  ASSERT_TRUE(shapes.ok()) << shapes.status();
  EXPECT_EQ((*shapes)[2].height, 4u);
  EXPECT_EQ((*shapes)[2].width, 5u);
  EXPECT_EQ((*shapes)[2].channels, 3u);
}

TEST(FlatModelTest, FilesWithoutPReluStayVersionOneAndVersionOneStillLoads) {
  // MoveNet's file (written before version 2) must load unchanged, and a
  // model without the new op is written as version 1 for older builds.
  const std::string tiny = SerializeFlatModel(TinyModel());
  EXPECT_EQ(FileVersion(tiny), 1u);
  EXPECT_TRUE(ParseFlatModel(tiny).ok());
  EXPECT_EQ(FileVersion(SerializeFlatModel(PoolingModel())), 1u);
  // Version 2 of the same layers is as good.
  EXPECT_TRUE(ParseFlatModel(WithVersion(tiny, 2)).ok());
}

TEST(FlatModelTest, APReluInAVersionOneFileIsRefused) {
  const auto parsed = ParseFlatModel(WithVersion(SerializeFlatModel(PReluModel()), 1));
  EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(parsed.status().message(), HasSubstr("layer 1"));
  EXPECT_THAT(parsed.status().message(), HasSubstr("needs format version 2"));
}

TEST(FlatModelTest, PReluNeedsOneSlopePerChannelAndNoClamp) {
  FlatModel short_slopes = PReluModel();
  short_slopes.layers[1].filter.pop_back();
  EXPECT_THAT(CheckFlatModel(short_slopes).message(), HasSubstr("filter"));
  // From a file the missing slope runs into the outputs: still refused.
  EXPECT_EQ(ParseFlatModel(SerializeFlatModel(short_slopes)).status().code(),
            absl::StatusCode::kInvalidArgument);
  FlatModel clamped = PReluModel();
  clamped.layers[1].output_min = 0.0f;  // XNNPACK's PReLU could not apply it
  EXPECT_THAT(CheckFlatModel(clamped).message(), HasSubstr("no output clamp"));
  FlatModel with_bias = PReluModel();
  with_bias.layers[1].bias = {1.0f, 1.0f, 1.0f};
  EXPECT_THAT(CheckFlatModel(with_bias).message(), HasSubstr("bias"));
  FlatModel new_channels = PReluModel();
  new_channels.layers[1].output_channels = 4;
  new_channels.layers[1].filter.push_back(1.0f);
  new_channels.outputs[0].channels = 4;
  EXPECT_THAT(CheckFlatModel(new_channels).message(), HasSubstr("keep its channel count"));
}

TEST(FlatModelTest, MissingFileIsAFailedPreconditionNamingSetup) {
  const auto model = LoadFlatModel("/nonexistent/movenet.xnn");
  ASSERT_EQ(model.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(model.status().message(), HasSubstr("scripts/setup"));
}

TEST(FlatModelTest, CorruptFileIsAFailedPreconditionNamingSetup) {
  std::string bytes = SerializeFlatModel(TinyModel());
  bytes.resize(bytes.size() - 1);
  const auto model = LoadFlatModel(WriteTemp("truncated.xnn", bytes));
  ASSERT_EQ(model.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(model.status().message(), HasSubstr("scripts/setup"));
  EXPECT_THAT(model.status().message(), HasSubstr("truncated.xnn"));
}

TEST(FlatModelTest, ValidFileLoads) {
  const auto model = LoadFlatModel(WriteTemp("tiny.xnn", SerializeFlatModel(TinyModel())));
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->layers.size(), 5u);
}

}  // namespace
}  // namespace pmf::nn
