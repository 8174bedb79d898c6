// dlib's face ResNet as pmf's flat model (pmf/nn/flat_model.h), so that
// XNNPACK runs it: dlib's own forward pass (OpenBLAS GEMM over im2col) takes
// 13-14 ms a chip on this 2-core machine, above the 12 ms budget of
// issue 4. The weights are taken from the loaded dlib network, not from a
// second file: one download, and the two backends cannot disagree on
// weights.
#pragma once

#include <array>

#include "dlib_resnet.h"
#include "pmf/core/status.h"
#include "pmf/nn/flat_model.h"

namespace pmf::face {

// What dlib's input_rgb_image layer does to a pixel before the first
// convolution: (value - average of that channel) / 256.
struct ResNetInputNormalisation {
  std::array<float, 3> rgb_mean{};  // dlib's averages of the training chips
  float scale = 1.0f / 256.0f;
};

struct ResNetFlatModel {
  nn::FlatModel model;  // RGB NHWC in (normalised as below), one 128-channel output
  ResNetInputNormalisation input;
};

// Layer by layer, input to output:
//   con (+ the affine after it folded into weights and bias, + relu as the
//   output clamp), max_pool, avg_pool (the skip path of a down-sampling
//   block), add_prev (+ relu), avg_pool_everything, fc_no_bias.
// add_prev sums tensors of different sizes index by index with zeros where
// one is missing (dlib's tt::add): the smaller side is zero-padded at its
// end (channels 32 -> 64, and 3x3 -> 4x4 at the 8 -> 4 px down-sampling).
// FAILED_PRECONDITION when the network is not laid out that way.
core::StatusOr<ResNetFlatModel> ToFlatModel(dlib_resnet::ResNet& net);

}  // namespace pmf::face
