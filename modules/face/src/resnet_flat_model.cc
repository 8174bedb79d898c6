#include "resnet_flat_model.h"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace pmf::face {
namespace {

using nn::FlatLayer;
using nn::FlatOp;
using nn::FlatShape;

// dlib's computational layer types, recognised by their template.
template <typename T>
struct IsCon : std::false_type {};
template <long F, long R, long C, int SY, int SX, int PY, int PX>
struct IsCon<dlib::con_<F, R, C, SY, SX, PY, PX>> : std::true_type {};
template <typename T>
struct IsMaxPool : std::false_type {};
template <long R, long C, int SY, int SX, int PY, int PX>
struct IsMaxPool<dlib::max_pool_<R, C, SY, SX, PY, PX>> : std::true_type {};
template <typename T>
struct IsAvgPool : std::false_type {};
template <long R, long C, int SY, int SX, int PY, int PX>
struct IsAvgPool<dlib::avg_pool_<R, C, SY, SX, PY, PX>> : std::true_type {};
template <typename T>
struct IsAddPrev : std::false_type {};
template <template <typename> class Tag>
struct IsAddPrev<dlib::add_prev_<Tag>> : std::true_type {};
template <typename T>
struct IsFc : std::false_type {};
template <unsigned long N, dlib::fc_bias_mode B>
struct IsFc<dlib::fc_<N, B>> : std::true_type {};

constexpr float kInf = std::numeric_limits<float>::infinity();

FlatLayer Unclamped(FlatOp op, std::uint32_t input, std::uint32_t channels) {
  FlatLayer layer;
  layer.op = op;
  layer.inputs = {input, nn::kFlatUnusedValue};
  layer.input_channels = layer.output_channels = channels;
  layer.output_min = -kInf;
  layer.output_max = kInf;
  return layer;
}

template <typename Pool>
void SetWindow(const Pool& pool, FlatLayer* layer) {
  layer->kernel_height = static_cast<std::uint32_t>(pool.nr());
  layer->kernel_width = static_cast<std::uint32_t>(pool.nc());
  layer->stride_height = static_cast<std::uint32_t>(pool.stride_y());
  layer->stride_width = static_cast<std::uint32_t>(pool.stride_x());
  layer->pad_top = layer->pad_bottom = static_cast<std::uint32_t>(pool.padding_y());
  layer->pad_left = layer->pad_right = static_cast<std::uint32_t>(pool.padding_x());
}

// Builds the flat model while dlib's layers are visited input first.
class Converter {
 public:
  explicit Converter(std::uint32_t input_size) : input_size_(input_size) {
    model_.input_channels = 3;
  }

  core::Status status() const { return status_; }
  nn::FlatModel Take() && {
    model_.outputs = {{"embedding", Current(), model_.layers.back().output_channels}};
    return std::move(model_);
  }

  template <typename Details>
  void Visit(Details& details) {
    if (!status_.ok()) return;
    using T = std::decay_t<Details>;
    if constexpr (IsCon<T>::value) {
      Con(details);
    } else if constexpr (std::is_same_v<T, dlib::affine_>) {
      Affine(details);
    } else if constexpr (std::is_same_v<T, dlib::relu_>) {
      Relu();
    } else if constexpr (IsMaxPool<T>::value) {
      FlatLayer pool = Unclamped(FlatOp::kMaxPool, Current(), Channels(Current()));
      SetWindow(details, &pool);
      Emit(std::move(pool));
      block_input_ = Current();  // the first residual block starts here
    } else if constexpr (IsAvgPool<T>::value) {
      AvgPool(details);
    } else if constexpr (IsAddPrev<T>::value) {
      AddPrev();
    } else if constexpr (IsFc<T>::value) {
      Fc(details);
    } else {
      Fail("a layer that is not in dlib's face ResNet");
    }
  }

 private:
  std::uint32_t Current() const { return static_cast<std::uint32_t>(model_.layers.size()); }
  std::uint32_t Channels(std::uint32_t value) const {
    return value == nn::kFlatInputValue ? model_.input_channels
                                        : model_.layers[value - 1].output_channels;
  }
  void Emit(FlatLayer layer) { model_.layers.push_back(std::move(layer)); }
  void Fail(const std::string& what) {
    status_ = absl::FailedPreconditionError(
        absl::StrCat("face ResNet layer ", model_.layers.size(), ": ", what));
  }
  FlatShape ShapeOf(std::uint32_t value) {
    auto shapes = nn::InferFlatShapes(model_, input_size_, input_size_);
    if (!shapes.ok()) {
      Fail(std::string(shapes.status().message()));
      return {};
    }
    return (*shapes)[value];
  }

  template <typename ConDetails>
  void Con(const ConDetails& con) {
    const auto filters = static_cast<std::uint32_t>(con.num_filters());
    const std::uint32_t in = Channels(Current());
    const auto kh = static_cast<std::uint32_t>(con.nr());
    const auto kw = static_cast<std::uint32_t>(con.nc());
    const dlib::tensor& params = con.get_layer_params();
    const std::size_t weights = std::size_t{filters} * in * kh * kw;
    const bool has_bias = !con.bias_is_disabled();
    if (params.size() != weights + (has_bias ? filters : 0)) {
      return Fail(absl::StrCat("convolution has ", params.size(), " parameters, expected ",
                               weights + (has_bias ? filters : 0)));
    }
    FlatLayer layer = Unclamped(FlatOp::kConv2d, Current(), in);
    layer.output_channels = filters;
    SetWindow(con, &layer);
    // dlib keeps filters as [out, in, h, w]; XNNPACK takes [out, h, w, in].
    const float* p = params.host();
    layer.filter.resize(weights);
    for (std::uint32_t o = 0; o < filters; ++o) {
      for (std::uint32_t i = 0; i < in; ++i) {
        for (std::uint32_t y = 0; y < kh; ++y) {
          for (std::uint32_t x = 0; x < kw; ++x) {
            layer.filter[((std::size_t{o} * kh + y) * kw + x) * in + i] =
                p[((std::size_t{o} * in + i) * kh + y) * kw + x];
          }
        }
      }
    }
    layer.bias.assign(filters, 0.0f);
    if (has_bias) std::copy(p + weights, p + weights + filters, layer.bias.begin());
    Emit(std::move(layer));
  }

  // affine: out = gamma * in + beta per channel (the trained batch norm,
  // frozen). Folded into the convolution before it.
  void Affine(dlib::affine_& affine) {
    if (model_.layers.empty() || model_.layers.back().op != FlatOp::kConv2d) {
      return Fail("affine that does not follow a convolution");
    }
    FlatLayer& conv = model_.layers.back();
    const auto gamma = affine.get_gamma();
    const auto beta = affine.get_beta();
    if (gamma.size() != conv.output_channels || beta.size() != conv.output_channels) {
      return Fail("affine with a per-pixel instead of a per-channel scale");
    }
    const float* g = gamma.host();
    const float* b = beta.host();
    const std::size_t per_filter = conv.filter.size() / conv.output_channels;
    for (std::uint32_t o = 0; o < conv.output_channels; ++o) {
      for (std::size_t k = 0; k < per_filter; ++k) conv.filter[o * per_filter + k] *= g[o];
      conv.bias[o] = g[o] * conv.bias[o] + b[o];
    }
  }

  void Relu() {
    if (model_.layers.empty()) return Fail("relu on the input");
    FlatLayer& last = model_.layers.back();
    if (last.op != FlatOp::kConv2d && last.op != FlatOp::kAdd) {
      return Fail("relu after neither a convolution nor an add");
    }
    last.output_min = 0.0f;
    // A relu after an add ends a residual block: the next one starts here.
    if (last.op == FlatOp::kAdd) block_input_ = Current();
  }

  template <typename Pool>
  void AvgPool(const Pool& pool) {
    if (pool.nr() == 0 && pool.nc() == 0) {  // avg_pool_everything
      Emit(Unclamped(FlatOp::kGlobalAveragePool, Current(), Channels(Current())));
      return;
    }
    // The skip path of residual_down: it pools the block's input.
    if (block_input_ == nn::kFlatUnusedValue) return Fail("average pool outside a block");
    FlatLayer layer = Unclamped(FlatOp::kAveragePool, block_input_, Channels(block_input_));
    SetWindow(pool, &layer);
    Emit(std::move(layer));
    pooled_skip_ = Current();
  }

  // Zero-pads `value` at its end up to `shape` (no layer when it fits).
  std::uint32_t PadTo(std::uint32_t value, const FlatShape& shape) {
    const FlatShape have = ShapeOf(value);
    if (have.height == shape.height && have.width == shape.width &&
        have.channels == shape.channels) {
      return value;
    }
    FlatLayer pad = Unclamped(FlatOp::kZeroPad, value, have.channels);
    pad.output_channels = shape.channels;
    pad.pad_bottom = shape.height - have.height;
    pad.pad_right = shape.width - have.width;
    Emit(std::move(pad));
    return Current();
  }

  void AddPrev() {
    if (block_input_ == nn::kFlatUnusedValue) return Fail("add_prev outside a block");
    const std::uint32_t skip = pooled_skip_ != nn::kFlatUnusedValue ? pooled_skip_ : block_input_;
    // The block's output is the layer before the skip path's pool, if any.
    const std::uint32_t branch =
        pooled_skip_ != nn::kFlatUnusedValue ? pooled_skip_ - 1 : Current();
    pooled_skip_ = nn::kFlatUnusedValue;
    const FlatShape a = ShapeOf(branch), b = ShapeOf(skip);
    if (!status_.ok()) return;
    const FlatShape sum{std::max(a.height, b.height), std::max(a.width, b.width),
                        std::max(a.channels, b.channels)};
    const std::uint32_t padded_branch = PadTo(branch, sum);
    const std::uint32_t padded_skip = PadTo(skip, sum);
    FlatLayer add = Unclamped(FlatOp::kAdd, padded_branch, sum.channels);
    add.inputs[1] = padded_skip;
    Emit(std::move(add));
  }

  template <typename FcDetails>
  void Fc(const FcDetails& fc) {
    const std::uint32_t in = Channels(Current());
    const auto out = static_cast<std::uint32_t>(fc.get_num_outputs());
    const dlib::tensor& params = fc.get_layer_params();
    // fc_no_bias: the parameters are the weights alone.
    if (params.size() != std::size_t{in} * out) {
      return Fail(absl::StrCat("fully connected layer has ", params.size(),
                               " parameters, expected ", std::size_t{in} * out, " (", in, " in x ",
                               out, " out, no bias)"));
    }
    FlatLayer layer = Unclamped(FlatOp::kFullyConnected, Current(), in);
    layer.output_channels = out;
    // dlib computes in x W with W [in, out]; XNNPACK takes [out, in].
    const float* w = params.host();
    layer.filter.resize(params.size());
    for (std::uint32_t i = 0; i < in; ++i) {
      for (std::uint32_t o = 0; o < out; ++o) {
        layer.filter[std::size_t{o} * in + i] = w[std::size_t{i} * out + o];
      }
    }
    Emit(std::move(layer));
  }

  std::uint32_t input_size_;
  nn::FlatModel model_;
  core::Status status_;
  std::uint32_t block_input_ = nn::kFlatUnusedValue;
  std::uint32_t pooled_skip_ = nn::kFlatUnusedValue;
};

}  // namespace

core::StatusOr<ResNetFlatModel> ToFlatModel(dlib_resnet::ResNet& net) {
  // dlib visits from the loss layer down to the input; the flat model is
  // built input first.
  std::vector<std::function<void(Converter&)>> layers;
  dlib::visit_computational_layers(net, [&](auto& details) {
    layers.push_back([&details](Converter& converter) { converter.Visit(details); });
  });
  Converter converter(dlib_resnet::kInputSize);
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) (*it)(converter);
  PMF_RETURN_IF_ERROR(converter.status());
  ResNetFlatModel result;
  result.model = std::move(converter).Take();
  if (result.model.layers.empty() || result.model.layers.back().op != FlatOp::kFullyConnected) {
    return absl::FailedPreconditionError("face ResNet does not end in a fully connected layer");
  }
  PMF_RETURN_IF_ERROR(nn::CheckFlatModel(result.model));
  const auto& input = dlib::input_layer(net);
  result.input.rgb_mean = {input.get_avg_red(), input.get_avg_green(), input.get_avg_blue()};
  return result;
}

}  // namespace pmf::face
