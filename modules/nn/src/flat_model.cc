#include "pmf/nn/flat_model.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#include <zlib.h>

#include "absl/strings/str_cat.h"

namespace pmf::nn {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the flat model file is little-endian and read in place");

constexpr std::size_t kHeaderBytes = 8 + 4 * 4;
constexpr std::size_t kCrcBytes = 4;
// A name longer than this is a damaged length field, not a head name.
constexpr std::uint32_t kMaxNameBytes = 256;

// Sequential little-endian reads that fail instead of running past the end.
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  bool U32(std::uint32_t* value) { return Raw(value, sizeof(*value)); }
  bool F32(float* value) { return Raw(value, sizeof(*value)); }
  bool Floats(std::uint64_t count, std::vector<float>* out) {
    if (count > Remaining() / sizeof(float)) return false;  // before allocating
    out->resize(count);
    return Raw(out->data(), count * sizeof(float));
  }
  bool Text(std::uint32_t length, std::string* out) {
    if (length > Remaining()) return false;
    out->assign(bytes_.substr(offset_, length));
    offset_ += length;
    return true;
  }
  std::size_t Remaining() const { return bytes_.size() - offset_; }
  std::size_t offset() const { return offset_; }

 private:
  bool Raw(void* out, std::size_t count) {
    if (count > Remaining()) return false;
    // An empty tensor's vector has no storage: memcpy to null is undefined
    // even for zero bytes (UBSan reports it).
    if (count == 0) return true;
    std::memcpy(out, bytes_.data() + offset_, count);
    offset_ += count;
    return true;
  }

  std::string_view bytes_;
  std::size_t offset_ = 0;
};

absl::Status Invalid(const std::string& what) { return absl::InvalidArgumentError(what); }

absl::Status LayerError(std::size_t index, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat("layer ", index, ": ", what));
}

bool ReadRecord(ByteReader* reader, FlatLayer* layer, std::uint32_t* has_bias) {
  std::uint32_t op = 0;
  std::uint32_t* const fields[] = {
      &op,
      &layer->inputs[0],
      &layer->inputs[1],
      &layer->input_channels,
      &layer->output_channels,
      &layer->kernel_height,
      &layer->kernel_width,
      &layer->stride_height,
      &layer->stride_width,
      &layer->pad_top,
      &layer->pad_right,
      &layer->pad_bottom,
      &layer->pad_left,
      &layer->depth_multiplier,
      has_bias,
  };
  for (std::uint32_t* field : fields) {
    if (!reader->U32(field)) return false;
  }
  if (!reader->F32(&layer->output_min) || !reader->F32(&layer->output_max)) return false;
  layer->op = static_cast<FlatOp>(op);
  return true;
}

bool IsConvolution(FlatOp op) { return op == FlatOp::kConv2d || op == FlatOp::kDepthwiseConv2d; }
bool HasWeights(FlatOp op) { return IsConvolution(op) || op == FlatOp::kFullyConnected; }
// Slides a kernel over the input: output size from kernel, stride and pads.
bool IsWindowed(FlatOp op) {
  return IsConvolution(op) || op == FlatOp::kMaxPool || op == FlatOp::kAveragePool;
}
bool ChangesChannels(FlatOp op) { return HasWeights(op) || op == FlatOp::kZeroPad; }

std::uint64_t FilterCount(const FlatLayer& layer) {
  const std::uint64_t window = std::uint64_t{layer.kernel_height} * layer.kernel_width;
  if (layer.op == FlatOp::kConv2d) return window * layer.output_channels * layer.input_channels;
  if (layer.op == FlatOp::kDepthwiseConv2d) return window * layer.output_channels;
  if (layer.op == FlatOp::kFullyConnected) {
    return std::uint64_t{layer.output_channels} * layer.input_channels;
  }
  if (layer.op == FlatOp::kPRelu) return layer.output_channels;  // one slope per channel
  return 0;
}

// Everything about a layer that does not depend on the input size.
// `version`: the file's (kFlatModelVersion for a model built in memory).
absl::Status CheckLayer(const FlatLayer& layer, std::uint32_t has_bias, std::size_t index,
                        const std::vector<std::uint32_t>& channels, std::uint32_t version) {
  const std::uint32_t op = static_cast<std::uint32_t>(layer.op);
  if (op < 1 || op > static_cast<std::uint32_t>(FlatOp::kPRelu)) {
    return LayerError(index, absl::StrCat("unknown op ", op));
  }
  if (FlatOpVersion(layer.op) > version) {
    return LayerError(index,
                      absl::StrCat("op ", op, " needs format version ", FlatOpVersion(layer.op),
                                   ", the file is version ", version));
  }
  // Bounds far above MoveNet's (3x3 kernels, stride 2, 1280 channels) that
  // keep every size product below 2^63 and every shape product below 2^32.
  constexpr std::uint32_t kMaxKernel = 16, kMaxStride = 8, kMaxChannels = 1u << 16;
  if (layer.kernel_height > kMaxKernel || layer.kernel_width > kMaxKernel ||
      layer.stride_height > kMaxStride || layer.stride_width > kMaxStride ||
      layer.pad_top > kMaxKernel || layer.pad_bottom > kMaxKernel || layer.pad_left > kMaxKernel ||
      layer.pad_right > kMaxKernel || layer.input_channels > kMaxChannels ||
      layer.output_channels > kMaxChannels) {
    return LayerError(index, "kernel, stride, padding or channel count out of range");
  }
  if (layer.inputs[0] >= channels.size()) {
    return LayerError(index, "input is not an earlier value (not in topological order)");
  }
  const bool binary = layer.op == FlatOp::kAdd;
  if (binary != (layer.inputs[1] != kFlatUnusedValue) ||
      (binary && layer.inputs[1] >= channels.size())) {
    return LayerError(index, "wrong second input");
  }
  if (layer.input_channels != channels[layer.inputs[0]] || layer.output_channels == 0) {
    return LayerError(index, absl::StrCat("takes ", layer.input_channels,
                                          " channels, its input has ", channels[layer.inputs[0]]));
  }
  if (binary && channels[layer.inputs[1]] != layer.input_channels) {
    return LayerError(index, "adds values of different channel counts");
  }
  if (!ChangesChannels(layer.op) && layer.output_channels != layer.input_channels) {
    return LayerError(index, "must keep its channel count");
  }
  if (layer.op == FlatOp::kZeroPad && layer.output_channels < layer.input_channels) {
    return LayerError(index, "padding cannot remove channels");
  }
  if (layer.op == FlatOp::kDepthwiseConv2d &&
      std::uint64_t{layer.input_channels} * layer.depth_multiplier != layer.output_channels) {
    return LayerError(index, "depthwise output channels != input channels x multiplier");
  }
  if (layer.kernel_height == 0 || layer.kernel_width == 0 || layer.stride_height == 0 ||
      layer.stride_width == 0 || layer.depth_multiplier == 0) {
    return LayerError(index, "zero kernel size, stride or multiplier");
  }
  if (has_bias > 1 || (has_bias && !HasWeights(layer.op))) {
    return LayerError(index, "has_bias must be 0, or 1 on a convolution or fully connected layer");
  }
  if (!(layer.output_min < layer.output_max)) return LayerError(index, "empty output clamp");
  // XNNPACK's PReLU node has no clamp: refuse one rather than drop it.
  if (layer.op == FlatOp::kPRelu && (layer.output_min != -std::numeric_limits<float>::infinity() ||
                                     layer.output_max != std::numeric_limits<float>::infinity())) {
    return LayerError(index, "a PReLU takes no output clamp");
  }
  return absl::OkStatus();
}

absl::Status ReadLayers(ByteReader* reader, std::uint32_t count, std::uint32_t version,
                        FlatModel* model) {
  std::vector<std::uint32_t> channels = {model->input_channels};
  for (std::uint32_t i = 0; i < count; ++i) {
    FlatLayer layer;
    std::uint32_t has_bias = 0;
    if (!ReadRecord(reader, &layer, &has_bias)) return LayerError(i, "record runs past the end");
    PMF_RETURN_IF_ERROR(CheckLayer(layer, has_bias, i, channels, version));
    if (!reader->Floats(FilterCount(layer), &layer.filter)) {
      return LayerError(i, "filter runs past the end");
    }
    if (has_bias && !reader->Floats(layer.output_channels, &layer.bias)) {
      return LayerError(i, "bias runs past the end");
    }
    channels.push_back(layer.output_channels);
    model->layers.push_back(std::move(layer));
  }
  return absl::OkStatus();
}

absl::Status CheckOutput(const FlatOutput& output, const FlatModel& model,
                         std::set<std::string>* names, std::set<std::uint32_t>* values) {
  if (output.value == kFlatInputValue || output.value > model.layers.size() ||
      model.layers[output.value - 1].output_channels != output.channels) {
    return Invalid(absl::StrCat("output ", output.name, " does not match a layer"));
  }
  // XNNPACK gives a value one external id.
  if (!names->insert(output.name).second || !values->insert(output.value).second) {
    return Invalid(absl::StrCat("output ", output.name, " or its value appears twice"));
  }
  return absl::OkStatus();
}

absl::Status ReadOutputs(ByteReader* reader, std::uint32_t count, FlatModel* model) {
  std::set<std::string> names;
  std::set<std::uint32_t> values;
  for (std::uint32_t i = 0; i < count; ++i) {
    FlatOutput output;
    std::uint32_t length = 0;
    if (!reader->U32(&output.value) || !reader->U32(&output.channels) || !reader->U32(&length) ||
        length > kMaxNameBytes || !reader->Text(length, &output.name)) {
      return Invalid(absl::StrCat("output ", i, " is damaged"));
    }
    PMF_RETURN_IF_ERROR(CheckOutput(output, *model, &names, &values));
    model->outputs.push_back(std::move(output));
  }
  return absl::OkStatus();
}

std::uint32_t Crc32(std::string_view bytes) {
  // zlib's crc32 takes a uInt length: feed it in chunks.
  uLong crc = crc32(0L, Z_NULL, 0);
  constexpr std::size_t kChunk = 1 << 30;
  for (std::size_t offset = 0; offset < bytes.size(); offset += kChunk) {
    const std::string_view chunk = bytes.substr(offset, kChunk);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(chunk.data()), static_cast<uInt>(chunk.size()));
  }
  return static_cast<std::uint32_t>(crc);
}

absl::Status CheckEnvelope(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes + kCrcBytes || bytes.substr(0, 8) != kFlatModelMagic) {
    return Invalid("not a pmf XNNPACK model (bad magic or too short)");
  }
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, sizeof(version));
  if (version < 1 || version > kFlatModelVersion) {
    return Invalid(absl::StrCat("format version ", version, ", this build reads versions 1 to ",
                                kFlatModelVersion));
  }
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, bytes.data() + bytes.size() - kCrcBytes, sizeof(stored_crc));
  if (Crc32(bytes.substr(0, bytes.size() - kCrcBytes)) != stored_crc) {
    return Invalid("checksum mismatch (truncated or damaged file)");
  }
  return absl::OkStatus();
}

void AppendU32(std::uint32_t value, std::string* out) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(value));
}

void AppendFloats(const float* values, std::size_t count, std::string* out) {
  out->append(reinterpret_cast<const char*>(values), count * sizeof(float));
}

// The oldest version that knows every op of the model.
std::uint32_t FileVersion(const FlatModel& model) {
  std::uint32_t version = 1;
  for (const FlatLayer& layer : model.layers) version = std::max(version, FlatOpVersion(layer.op));
  return version;
}

}  // namespace

std::uint32_t FlatOpVersion(FlatOp op) { return op == FlatOp::kPRelu ? 2 : 1; }

core::Status CheckFlatModel(const FlatModel& model) {
  if (model.input_channels == 0) return Invalid("no input channels");
  std::vector<std::uint32_t> channels = {model.input_channels};
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    const FlatLayer& layer = model.layers[i];
    PMF_RETURN_IF_ERROR(
        CheckLayer(layer, layer.bias.empty() ? 0 : 1, i, channels, kFlatModelVersion));
    if (layer.filter.size() != FilterCount(layer)) return LayerError(i, "wrong filter size");
    if (!layer.bias.empty() && layer.bias.size() != layer.output_channels) {
      return LayerError(i, "wrong bias size");
    }
    channels.push_back(layer.output_channels);
  }
  std::set<std::string> names;
  std::set<std::uint32_t> values;
  for (const FlatOutput& output : model.outputs) {
    PMF_RETURN_IF_ERROR(CheckOutput(output, model, &names, &values));
  }
  return absl::OkStatus();
}

core::StatusOr<FlatModel> ParseFlatModel(std::string_view bytes) {
  PMF_RETURN_IF_ERROR(CheckEnvelope(bytes));
  ByteReader reader(bytes.substr(0, bytes.size() - kCrcBytes));
  std::string magic;
  std::uint32_t version = 0;
  std::uint32_t layer_count = 0;
  std::uint32_t output_count = 0;
  FlatModel model;
  if (!reader.Text(8, &magic) || !reader.U32(&version) || !reader.U32(&model.input_channels) ||
      !reader.U32(&layer_count) || !reader.U32(&output_count) || model.input_channels == 0) {
    return Invalid("damaged header");
  }
  PMF_RETURN_IF_ERROR(ReadLayers(&reader, layer_count, version, &model));
  PMF_RETURN_IF_ERROR(ReadOutputs(&reader, output_count, &model));
  if (reader.Remaining() != 0) {
    return Invalid(absl::StrCat(reader.Remaining(), " unexpected bytes after the outputs"));
  }
  return model;
}

core::StatusOr<FlatModel> LoadFlatModel(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::FailedPreconditionError(
        absl::StrCat("network model not found at ", path.string(),
                     "; run scripts/setup to fetch and convert it"));
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto model = ParseFlatModel(bytes);
  if (!model.ok()) {
    return absl::FailedPreconditionError(absl::StrCat("network model ", path.string(),
                                                      " is unusable: ", model.status().message(),
                                                      "; run scripts/setup to convert it again"));
  }
  return model;
}

core::StatusOr<std::vector<FlatShape>> InferFlatShapes(const FlatModel& model, std::uint32_t height,
                                                       std::uint32_t width) {
  std::vector<FlatShape> shapes = {{height, width, model.input_channels}};
  for (std::size_t i = 0; i < model.layers.size(); ++i) {
    const FlatLayer& layer = model.layers[i];
    FlatShape shape = shapes[layer.inputs[0]];
    if (IsWindowed(layer.op)) {
      const std::uint64_t padded_h = std::uint64_t{shape.height} + layer.pad_top + layer.pad_bottom;
      const std::uint64_t padded_w = std::uint64_t{shape.width} + layer.pad_left + layer.pad_right;
      if (padded_h < layer.kernel_height || padded_w < layer.kernel_width) {
        return LayerError(i, absl::StrCat("input ", shape.height, "x", shape.width,
                                          " is smaller than the kernel"));
      }
      shape.height =
          static_cast<std::uint32_t>((padded_h - layer.kernel_height) / layer.stride_height + 1);
      shape.width =
          static_cast<std::uint32_t>((padded_w - layer.kernel_width) / layer.stride_width + 1);
    } else if (layer.op == FlatOp::kResizeBilinear) {
      // 64-bit products, then a bound: a crafted file must not wrap a size.
      constexpr std::uint64_t kMaxSide = 1u << 16;  // [px]
      const std::uint64_t height = std::uint64_t{shape.height} * layer.stride_height;
      const std::uint64_t width = std::uint64_t{shape.width} * layer.stride_width;
      if (height > kMaxSide || width > kMaxSide) {
        return LayerError(i, absl::StrCat("resizes to more than ", kMaxSide, " px"));
      }
      shape.height = static_cast<std::uint32_t>(height);
      shape.width = static_cast<std::uint32_t>(width);
    } else if (layer.op == FlatOp::kGlobalAveragePool) {
      shape.height = shape.width = 1;
    } else if (layer.op == FlatOp::kFullyConnected) {
      if (shape.height != 1 || shape.width != 1) {
        return LayerError(i, absl::StrCat("fully connected needs a 1x1 input, got ", shape.height,
                                          "x", shape.width));
      }
    } else if (layer.op == FlatOp::kZeroPad) {
      shape.height += layer.pad_top + layer.pad_bottom;  // pads <= 16 (CheckLayer)
      shape.width += layer.pad_left + layer.pad_right;
    } else if (layer.op == FlatOp::kAdd) {
      const FlatShape& other = shapes[layer.inputs[1]];
      if (other.height != shape.height || other.width != shape.width) {
        return LayerError(i, absl::StrCat("adds ", shape.height, "x", shape.width, " and ",
                                          other.height, "x", other.width));
      }
    }
    shape.channels = layer.output_channels;
    shapes.push_back(shape);
  }
  return shapes;
}

std::string SerializeFlatModel(const FlatModel& model) {
  std::string out(kFlatModelMagic);
  for (std::uint32_t value :
       {FileVersion(model), model.input_channels, static_cast<std::uint32_t>(model.layers.size()),
        static_cast<std::uint32_t>(model.outputs.size())}) {
    AppendU32(value, &out);
  }
  for (const FlatLayer& layer : model.layers) {
    for (std::uint32_t value :
         {static_cast<std::uint32_t>(layer.op), layer.inputs[0], layer.inputs[1],
          layer.input_channels, layer.output_channels, layer.kernel_height, layer.kernel_width,
          layer.stride_height, layer.stride_width, layer.pad_top, layer.pad_right, layer.pad_bottom,
          layer.pad_left, layer.depth_multiplier,
          static_cast<std::uint32_t>(!layer.bias.empty())}) {
      AppendU32(value, &out);
    }
    AppendFloats(&layer.output_min, 1, &out);
    AppendFloats(&layer.output_max, 1, &out);
    AppendFloats(layer.filter.data(), layer.filter.size(), &out);
    AppendFloats(layer.bias.data(), layer.bias.size(), &out);
  }
  for (const FlatOutput& output : model.outputs) {
    AppendU32(output.value, &out);
    AppendU32(output.channels, &out);
    AppendU32(static_cast<std::uint32_t>(output.name.size()), &out);
    out += output.name;
  }
  AppendU32(Crc32(out), &out);
  return out;
}

}  // namespace pmf::nn
