#include "pointwise_convolution.h"

#include <immintrin.h>

#include <algorithm>

#include <pthreadpool.h>

namespace pmf::nn {

struct PointwiseTileArgs {
  const float* input;     // the tile's first pixel
  const float* residual;  // the tile's first pixel, the panel's first channel; or null
  float* output;          // the same
  const float* panel;     // biases, then weights
  std::size_t input_channels, output_channels;
  int rows;     // valid pixels, <= MR
  int columns;  // valid output channels in the panel
  float output_min, output_max;
};

namespace {

constexpr int kVectorFloats = 16;  // one AVX-512 register
// Tasks are a panel times a block of tiles: at most this many pixels, and
// blocks small enough for at least kMinTasks tasks, so that threads balance
// (at MoveNet's 6x8 stage a 240-channel layer has 5 panels of 48 pixels:
// 5 tasks on 2 threads left one idle 40 % of the layer; as 30 tasks of one
// tile it reads each panel from L2 once per tile, from L3 once per core).
constexpr std::size_t kMaxPixelsPerTask = 96;
constexpr std::size_t kMinTasks = 16;

// min(max(v, lo), hi). The zero-masked forms: GCC 12's _mm512_min_ps and
// _mm512_max_ps pass an undefined vector through and warn of it.
__attribute__((target("avx512f"))) inline __m512 Clamp(__m512 v, __m512 lo, __m512 hi) {
  return _mm512_maskz_min_ps(0xFFFF, _mm512_maskz_max_ps(0xFFFF, v, lo), hi);
}

// MR pixels x NB vectors of 16 output channels, accumulated in MR * NB
// registers over every input channel: per input channel NB weight loads and
// MR broadcasts feed MR * NB FMAs. Rows past `rows` repeat the last pixel
// (computed, never stored).
template <int MR, int NB>
__attribute__((target("avx512f,fma"))) void Tile(const PointwiseTileArgs& args) {
  __m512 acc[MR][NB];
  for (int j = 0; j < NB; ++j) {
    const __m512 bias = _mm512_loadu_ps(args.panel + kVectorFloats * j);
    for (int r = 0; r < MR; ++r) acc[r][j] = bias;
  }
  const float* rows[MR];
  for (int r = 0; r < MR; ++r) {
    rows[r] =
        args.input + static_cast<std::size_t>(std::min(r, args.rows - 1)) * args.input_channels;
  }
  const float* weights = args.panel + kVectorFloats * NB;
  for (std::size_t k = 0; k < args.input_channels; ++k, weights += kVectorFloats * NB) {
    __m512 w[NB];
    for (int j = 0; j < NB; ++j) w[j] = _mm512_loadu_ps(weights + kVectorFloats * j);
    for (int r = 0; r < MR; ++r) {
      const __m512 x = _mm512_set1_ps(rows[r][k]);
      for (int j = 0; j < NB; ++j) acc[r][j] = _mm512_fmadd_ps(x, w[j], acc[r][j]);
    }
  }
  const __m512 lo = _mm512_set1_ps(args.output_min);
  const __m512 hi = _mm512_set1_ps(args.output_max);
  for (int r = 0; r < MR && r < args.rows; ++r) {
    const std::size_t offset = static_cast<std::size_t>(r) * args.output_channels;
    for (int j = 0; j < NB; ++j) {
      const int left = args.columns - kVectorFloats * j;
      if (left <= 0) break;
      const __mmask16 mask =
          left >= kVectorFloats ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << left) - 1);
      __m512 v = acc[r][j];
      if (args.residual != nullptr) {
        v = _mm512_add_ps(v,
                          _mm512_maskz_loadu_ps(mask, args.residual + offset + kVectorFloats * j));
      }
      v = Clamp(v, lo, hi);
      _mm512_mask_storeu_ps(args.output + offset + kVectorFloats * j, mask, v);
    }
  }
}

// The tile by output channels: 24 accumulators where the channels fill
// three vectors; fewer channels take narrower tiles, which waste less of
// each vector (measured on MoveNet's shapes: 24 channels ran at 152
// GFLOP/s as 12x32 tiles, 104 as 8x48).
struct TileShape {
  int rows, vectors;
  void (*run)(const PointwiseTileArgs&);
};

TileShape TileFor(std::size_t output_channels) {
  if (output_channels <= 16) return {8, 1, Tile<8, 1>};
  if (output_channels <= 32 || output_channels == 64) return {12, 2, Tile<12, 2>};
  return {8, 3, Tile<8, 3>};
}

}  // namespace

struct PointwiseConvolution::Task {
  const PointwiseConvolution* convolution;
  const float* input;
  const float* residual;
  float* output;
  std::size_t pixels;
  std::size_t block_pixels;  // a multiple of the tile's rows
};

bool PointwiseConvolution::CpuSupported() {
  __builtin_cpu_init();
  // GCC's check includes the OS saving the AVX-512 registers (XGETBV).
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma");
}

PointwiseConvolution::PointwiseConvolution(const FlatLayer& layer, float output_min,
                                           float output_max)
    : input_channels_(layer.input_channels),
      output_channels_(layer.output_channels),
      output_min_(output_min),
      output_max_(output_max) {
  const TileShape tile = TileFor(output_channels_);
  tile_ = tile.run;
  tile_rows_ = tile.rows;
  panel_width_ = static_cast<std::size_t>(kVectorFloats) * tile.vectors;
  panels_ = (output_channels_ + panel_width_ - 1) / panel_width_;
  const std::size_t panel_floats = (input_channels_ + 1) * panel_width_;
  packed_.assign(panels_ * panel_floats, 0.0f);
  for (std::size_t p = 0; p < panels_; ++p) {
    float* panel = packed_.data() + p * panel_floats;
    for (std::size_t j = 0; j < panel_width_; ++j) {
      const std::size_t n = p * panel_width_ + j;
      if (n >= output_channels_) break;
      if (!layer.bias.empty()) panel[j] = layer.bias[n];
      for (std::size_t k = 0; k < input_channels_; ++k) {
        panel[(k + 1) * panel_width_ + j] = layer.filter[n * input_channels_ + k];
      }
    }
  }
}

void PointwiseConvolution::Run(const float* input, const float* residual, float* output,
                               std::size_t pixels, pthreadpool* pool, std::uint32_t flags) const {
  const std::size_t rows = static_cast<std::size_t>(tile_rows_);
  const std::size_t tiles = (pixels + rows - 1) / rows;
  const std::size_t tiles_per_block =
      std::clamp<std::size_t>(tiles * panels_ / kMinTasks, 1, kMaxPixelsPerTask / rows);
  Task task{this, input, residual, output, pixels, tiles_per_block * rows};
  const std::size_t blocks = (tiles + tiles_per_block - 1) / tiles_per_block;
  // pthreadpool hands each thread a contiguous run of tasks. Where the
  // activations outweigh the weights, a thread takes whole blocks of pixels
  // (all their channels), so that the next layer, which XNNPACK splits by
  // output rows, finds its rows in the core that wrote them; otherwise whole
  // panels, so that each core reads its share of the weights once.
  const bool pixels_outer =
      pixels * (input_channels_ + output_channels_) >= input_channels_ * output_channels_;
  if (pixels_outer) {
    pthreadpool_parallelize_2d(
        pool,
        [](void* context, std::size_t block, std::size_t panel) { RunTask(context, panel, block); },
        &task, blocks, panels_, flags);
  } else {
    pthreadpool_parallelize_2d(pool, &RunTask, &task, panels_, blocks, flags);
  }
}

void PointwiseConvolution::RunTask(void* context, std::size_t panel, std::size_t block) {
  const Task& task = *static_cast<const Task*>(context);
  const PointwiseConvolution& conv = *task.convolution;
  const std::size_t first_channel = panel * conv.panel_width_;
  PointwiseTileArgs args{};
  args.panel = conv.packed_.data() + panel * (conv.input_channels_ + 1) * conv.panel_width_;
  args.input_channels = conv.input_channels_;
  args.output_channels = conv.output_channels_;
  args.columns =
      static_cast<int>(std::min(conv.panel_width_, conv.output_channels_ - first_channel));
  args.output_min = conv.output_min_;
  args.output_max = conv.output_max_;
  const std::size_t end = std::min(task.pixels, (block + 1) * task.block_pixels);
  for (std::size_t m = block * task.block_pixels; m < end; m += conv.tile_rows_) {
    args.rows = static_cast<int>(std::min<std::size_t>(conv.tile_rows_, end - m));
    args.input = task.input + m * conv.input_channels_;
    const std::size_t offset = m * conv.output_channels_ + first_channel;
    args.residual = task.residual != nullptr ? task.residual + offset : nullptr;
    args.output = task.output + offset;
    conv.tile_(args);
  }
}

}  // namespace pmf::nn
