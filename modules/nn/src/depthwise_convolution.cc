#include "depthwise_convolution.h"

#include <immintrin.h>

#include <algorithm>

#include <pthreadpool.h>

namespace pmf::nn {
namespace {

constexpr int kVectorFloats = 16;
constexpr int kTaps = 9;
// Output pixels computed together along a row: with stride 1 they read 6
// input columns a row instead of 12 (4 x 3), and 4 + 9 + 9 + 3 registers
// (accumulators, filter, inputs, bias and clamp) fit AVX-512's 32.
constexpr int kPixelsTogether = 4;
// At least this many tasks (rows x channel groups), for two threads to
// balance on MoveNet's 6x8 stage (6 rows: 1440 channels in groups).
constexpr std::size_t kMinTasks = 24;

// min(max(v, lo), hi). The zero-masked forms: GCC 12's _mm512_min_ps and
// _mm512_max_ps pass an undefined vector through and warn of it.
__attribute__((target("avx512f"))) inline __m512 Clamp(__m512 v, __m512 lo, __m512 hi) {
  return _mm512_maskz_min_ps(0xFFFF, _mm512_maskz_max_ps(0xFFFF, v, lo), hi);
}

// One 16-channel block of a row: its filter, bias and clamp in registers.
struct Block {
  __m512 w[kTaps];
  __m512 bias, lo, hi;
  __mmask16 mask;
};

struct RowArgs {
  const float* rows[3];  // input rows oy * stride - pad_top + ky (or zeros)
  float* output;         // the output row
  std::size_t channels;
  int in_width, out_width, stride, pad_left;
};

__attribute__((target("avx512f"))) inline __m512 Finish(const Block& b, __m512 acc) {
  return Clamp(acc, b.lo, b.hi);
}

// An output pixel whose window may leave the row: taps outside read nothing.
__attribute__((target("avx512f,fma"))) void EdgePixel(const RowArgs& a, const Block& b,
                                                      std::size_t c, int ox) {
  __m512 acc = b.bias;
  for (int kx = 0; kx < 3; ++kx) {
    const int ix = ox * a.stride - a.pad_left + kx;
    if (ix < 0 || ix >= a.in_width) continue;
    for (int ky = 0; ky < 3; ++ky) {
      const __m512 x = _mm512_maskz_loadu_ps(b.mask, a.rows[ky] + ix * a.channels + c);
      acc = _mm512_fmadd_ps(x, b.w[ky * 3 + kx], acc);
    }
  }
  _mm512_mask_storeu_ps(a.output + ox * a.channels + c, b.mask, Finish(b, acc));
}

// X output pixels from ox on, every tap inside the row: each row's input
// columns loaded once for all X.
template <int S, int X>
__attribute__((target("avx512f,fma"))) void InnerPixels(const RowArgs& a, const Block& b,
                                                        std::size_t c, int ox) {
  constexpr int kColumns = (X - 1) * S + 3;
  __m512 acc[X];
  for (int o = 0; o < X; ++o) acc[o] = b.bias;
  const std::size_t first = static_cast<std::size_t>(ox * S - a.pad_left) * a.channels + c;
  for (int ky = 0; ky < 3; ++ky) {
    const float* row = a.rows[ky] + first;
    __m512 x[kColumns];
    for (int k = 0; k < kColumns; ++k) x[k] = _mm512_maskz_loadu_ps(b.mask, row + k * a.channels);
    for (int kx = 0; kx < 3; ++kx) {
      for (int o = 0; o < X; ++o) {
        acc[o] = _mm512_fmadd_ps(x[o * S + kx], b.w[ky * 3 + kx], acc[o]);
      }
    }
  }
  for (int o = 0; o < X; ++o) {
    _mm512_mask_storeu_ps(a.output + (ox + o) * a.channels + c, b.mask, Finish(b, acc[o]));
  }
}

template <int S>
__attribute__((target("avx512f,fma"))) void Row(const RowArgs& a, const float* filter,
                                                const float* bias, float lo, float hi,
                                                std::size_t first_block, std::size_t blocks) {
  // Output pixels whose whole window lies in the row: [inner_begin, inner_end).
  const int inner_begin = std::min(a.out_width, (a.pad_left + S - 1) / S);
  const int last_start = a.in_width - 3 + a.pad_left;  // ox * S <= this
  const int inner_end =
      last_start < 0 ? inner_begin : std::clamp(last_start / S + 1, inner_begin, a.out_width);
  for (std::size_t block = first_block; block < first_block + blocks; ++block) {
    const std::size_t c = block * kVectorFloats;
    Block b;
    const std::size_t left = a.channels - c;
    b.mask = left >= kVectorFloats ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << left) - 1);
    for (int t = 0; t < kTaps; ++t)
      b.w[t] = _mm512_maskz_loadu_ps(b.mask, filter + t * a.channels + c);
    b.bias = _mm512_maskz_loadu_ps(b.mask, bias + c);
    b.lo = _mm512_set1_ps(lo);
    b.hi = _mm512_set1_ps(hi);
    int ox = 0;
    for (; ox < inner_begin; ++ox) EdgePixel(a, b, c, ox);
    for (; ox + kPixelsTogether <= inner_end; ox += kPixelsTogether) {
      InnerPixels<S, kPixelsTogether>(a, b, c, ox);
    }
    for (; ox < inner_end; ++ox) InnerPixels<S, 1>(a, b, c, ox);
    for (; ox < a.out_width; ++ox) EdgePixel(a, b, c, ox);
  }
}

}  // namespace

struct DepthwiseConvolution::Task {
  const DepthwiseConvolution* convolution;
  const float* input;
  float* output;
};

bool DepthwiseConvolution::Handles(const FlatLayer& layer) {
  return layer.op == FlatOp::kDepthwiseConv2d && layer.kernel_height == 3 &&
         layer.kernel_width == 3 && layer.depth_multiplier == 1 &&
         layer.stride_height == layer.stride_width &&
         (layer.stride_height == 1 || layer.stride_height == 2) && layer.pad_top < 3 &&
         layer.pad_left < 3 && layer.pad_bottom < 3 && layer.pad_right < 3;
}

DepthwiseConvolution::DepthwiseConvolution(const FlatLayer& layer, const FlatShape& input,
                                           const FlatShape& output)
    : in_(input),
      out_(output),
      stride_(static_cast<int>(layer.stride_height)),
      pad_top_(static_cast<int>(layer.pad_top)),
      pad_left_(static_cast<int>(layer.pad_left)),
      filter_(layer.filter),
      bias_(layer.bias),
      output_min_(layer.output_min),
      output_max_(layer.output_max) {
  if (bias_.empty()) bias_.assign(in_.channels, 0.0f);
  zero_row_.assign(std::size_t{in_.width} * in_.channels, 0.0f);
  blocks_ = (in_.channels + kVectorFloats - 1) / kVectorFloats;
  const std::size_t groups =
      std::clamp<std::size_t>((kMinTasks + out_.height - 1) / out_.height, 1, blocks_);
  blocks_per_group_ = (blocks_ + groups - 1) / groups;
}

void DepthwiseConvolution::Run(const float* input, float* output, pthreadpool* pool,
                               std::uint32_t flags) const {
  Task task{this, input, output};
  const std::size_t groups = (blocks_ + blocks_per_group_ - 1) / blocks_per_group_;
  pthreadpool_parallelize_2d(pool, &RunTask, &task, out_.height, groups, flags);
}

void DepthwiseConvolution::RunTask(void* context, std::size_t row, std::size_t group) {
  const Task& task = *static_cast<const Task*>(context);
  const DepthwiseConvolution& conv = *task.convolution;
  const std::size_t row_floats = std::size_t{conv.in_.width} * conv.in_.channels;
  RowArgs args{};
  for (int ky = 0; ky < 3; ++ky) {
    const int iy = static_cast<int>(row) * conv.stride_ - conv.pad_top_ + ky;
    args.rows[ky] = iy < 0 || iy >= static_cast<int>(conv.in_.height)
                        ? conv.zero_row_.data()
                        : task.input + static_cast<std::size_t>(iy) * row_floats;
  }
  args.output = task.output + row * std::size_t{conv.out_.width} * conv.out_.channels;
  args.channels = conv.in_.channels;
  args.in_width = static_cast<int>(conv.in_.width);
  args.out_width = static_cast<int>(conv.out_.width);
  args.stride = conv.stride_;
  args.pad_left = conv.pad_left_;
  const std::size_t first = group * conv.blocks_per_group_;
  const std::size_t blocks = std::min(conv.blocks_per_group_, conv.blocks_ - first);
  if (conv.stride_ == 1) {
    Row<1>(args, conv.filter_.data(), conv.bias_.data(), conv.output_min_, conv.output_max_, first,
           blocks);
  } else {
    Row<2>(args, conv.filter_.data(), conv.bias_.data(), conv.output_min_, conv.output_max_, first,
           blocks);
  }
}

}  // namespace pmf::nn
