// pmf's flat file of a convolutional network for XNNPACK, as written by
// scripts/convert_movenet.py --xnnpack-out (its module docstring is the format
// specification). XNNPACK has no model format: the file holds, layer by layer
// in topological order, what its subgraph calls need (op, strides, asymmetric
// pads, output clamp, float32 weights in XNNPACK's layouts). No XNNPACK here:
// reading and shape checks only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"

namespace pmf::nn {

// Must match FLAT_MAGIC / FLAT_VERSION in scripts/convert_movenet.py. A file
// carries the oldest version that knows every op it uses (FlatOpVersion), so
// files without the ops a version added stay readable by older builds; this
// build reads versions 1 to kFlatModelVersion.
inline constexpr std::string_view kFlatModelMagic{"PMF-XNN\0", 8};
inline constexpr std::uint32_t kFlatModelVersion = 2;
// Value id 0 is the input image; layer i produces value i + 1.
inline constexpr std::uint32_t kFlatInputValue = 0;
inline constexpr std::uint32_t kFlatUnusedValue = 0xFFFFFFFF;

enum class FlatOp : std::uint32_t {
  kConv2d = 1,           // filter OHWI [out, kh, kw, in]
  kDepthwiseConv2d = 2,  // filter [1, kh, kw, in * depth_multiplier]
  kAdd = 3,              // input0 + input1, equal shapes
  kResizeBilinear = 4,   // x stride (the factor), half-pixel centres
  kSigmoid = 5,
  // Built in memory from dlib's face ResNet (modules/face), not written by the
  // MoveNet converter:
  kMaxPool = 6,            // kernel, stride, pads; channels kept
  kAveragePool = 7,        // kernel, stride, pads (left out of the average); channels kept
  kGlobalAveragePool = 8,  // -> 1x1, channels kept
  kFullyConnected = 9,     // 1x1 input; filter [out, in]
  kZeroPad = 10,           // pads in px, then output_channels - input_channels zero channels
  // Version 2 (MediaPipe's face mesh, scripts/convert_facemesh.py):
  kPRelu = 11,  // x >= 0 ? x : slope[c] * x; filter = slope [channels]; channels kept
};

// The first file version that has `op` (1 for ops 1-10, 2 for kPRelu).
std::uint32_t FlatOpVersion(FlatOp op);

struct FlatLayer {
  FlatOp op = FlatOp::kConv2d;
  std::array<std::uint32_t, 2> inputs = {kFlatUnusedValue, kFlatUnusedValue};
  std::uint32_t input_channels = 0;
  std::uint32_t output_channels = 0;
  std::uint32_t kernel_height = 1;
  std::uint32_t kernel_width = 1;
  std::uint32_t stride_height = 1;  // resize: upscale factor
  std::uint32_t stride_width = 1;
  // [px] implicit zeros around the input, XNNPACK's order.
  std::uint32_t pad_top = 0;
  std::uint32_t pad_right = 0;
  std::uint32_t pad_bottom = 0;
  std::uint32_t pad_left = 0;
  std::uint32_t depth_multiplier = 1;
  // Fused activation as a clamp (Relu6 = 0..6, Relu = 0..inf, none = -inf..inf).
  float output_min = 0.0f;
  float output_max = 0.0f;
  std::vector<float> filter;
  std::vector<float> bias;  // empty = no bias
};

struct FlatOutput {
  std::string name;
  std::uint32_t value = 0;
  std::uint32_t channels = 0;
};

struct FlatModel {
  std::uint32_t input_channels = 0;
  std::vector<FlatLayer> layers;
  std::vector<FlatOutput> outputs;
};

// NHWC shape of a value (batch 1).
struct FlatShape {
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::uint32_t channels = 0;
};

// Its elements: height x width x channels.
inline std::size_t Elements(const FlatShape& shape) {
  return std::size_t{shape.height} * shape.width * shape.channels;
}

// Parses and checks a whole file's bytes: magic, version, CRC-32, bounds,
// topological order, channel counts and weight sizes. INVALID_ARGUMENT with
// what is wrong.
core::StatusOr<FlatModel> ParseFlatModel(std::string_view bytes);

// The checks ParseFlatModel makes, for a model built in memory.
core::Status CheckFlatModel(const FlatModel& model);

// Reads and parses a file. A missing, unreadable or invalid file is
// FAILED_PRECONDITION naming scripts/setup (which writes it).
core::StatusOr<FlatModel> LoadFlatModel(const std::filesystem::path& path);

// Shapes of every value (index = value id) for an input of height x width,
// checking that each layer's output is at least 1x1 and that added values agree.
core::StatusOr<std::vector<FlatShape>> InferFlatShapes(const FlatModel& model, std::uint32_t height,
                                                       std::uint32_t width);

// Bytes of a model in the file format (the inverse of ParseFlatModel); for
// tests that build small networks by hand.
std::string SerializeFlatModel(const FlatModel& model);

}  // namespace pmf::nn
