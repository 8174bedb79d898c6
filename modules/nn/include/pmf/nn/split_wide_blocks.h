// Splits a flat model's wide pointwise blocks into narrower pieces whose
// weights stay in the core's cache, summed back with adds. Used by
// XnnpackGraph (XnnpackGraphOptions::split_weights_above_bytes).
//
// Why: XNNPACK 2022's GEMM walks the output pixels in tiles of 7 rows
// outermost and streams a layer's whole packed weights once per tile. At
// MoveNet's 6x8 stage (48 pixels: 7 tiles) a 1x1 convolution of 1440 -> 480
// channels holds 2.7 MB of weights, more than the 1 MB L2 of this EPYC, so
// the 7 passes come from L3: the 14 layers there took 2.49 ms inside the
// graph against 1.84 ms timed alone (pmf-pose-layers --prefix, 1 thread,
// 2026-12-25). The chain expand (1x1, clamp) -> [depthwise, clamp] ->
// project (1x1, no clamp) splits exactly along the expanded channels: each
// piece expands a slice, filters it depthwise, projects it to all output
// channels, and adds sum the pieces (the bias on the first), the same
// arithmetic up to the order of the sum.
#pragma once

#include <cstddef>

#include "pmf/nn/flat_model.h"

namespace pmf::nn {

// A copy of `model` with every such chain whose expand or project weights
// exceed max_weight_bytes split into the fewest equal pieces under it (a
// piece keeps a multiple of 16 channels: XNNPACK's AVX-512 tile). Values
// keep no ids: use the copy's outputs.
FlatModel SplitWideBlocks(const FlatModel& model, std::size_t max_weight_bytes);

}  // namespace pmf::nn
