// The range of every value of a flat model (flat_model.h) over calibration
// images: what XnnpackGraph needs to run layers on 8-bit integers (XNNPACK's
// QS8 operators), each value quantized per tensor, asymmetric, over its range.
// Written once by `pmf-pose-precision --calibrate` (scripts/setup runs it)
// into a small text file next to the model; no image is read at run time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/nn/flat_model.h"

namespace pmf::nn {

struct ValueRange {
  float min = 0.0f;
  float max = 0.0f;
};

// Index = flat value id (0 = the input, layer i's output = i + 1).
struct ValueRanges {
  std::vector<ValueRange> ranges;
};

// Widens `ranges` (sized to the model on first use) by one inference's
// values; `values[v]` holds value v's elements.
void WidenRanges(std::span<const std::span<const float>> values, ValueRanges& ranges);

// The file format: a first line "pmf-value-ranges 1 <number of values>", then
// one "<min> <max>" line per value, in value-id order.
std::string SerializeValueRanges(const ValueRanges& ranges);
core::StatusOr<ValueRanges> ParseValueRanges(const std::string& text);

// Reads a file and checks that it has one range per value of `model`. A
// missing or mismatched file is FAILED_PRECONDITION naming scripts/setup
// (which writes it).
core::StatusOr<ValueRanges> LoadValueRanges(const std::filesystem::path& path,
                                            const FlatModel& model);
core::Status SaveValueRanges(const ValueRanges& ranges, const std::filesystem::path& path);

}  // namespace pmf::nn
