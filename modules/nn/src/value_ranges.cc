#include "pmf/nn/value_ranges.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace pmf::nn {
namespace {

constexpr std::string_view kRangesHeader = "pmf-value-ranges";
constexpr int kRangesVersion = 1;

}  // namespace

void WidenRanges(std::span<const std::span<const float>> values, ValueRanges& ranges) {
  const bool first = ranges.ranges.empty();
  if (first) ranges.ranges.resize(values.size());
  for (std::size_t v = 0; v < values.size() && v < ranges.ranges.size(); ++v) {
    if (values[v].empty()) continue;
    const auto [lo, hi] = std::minmax_element(values[v].begin(), values[v].end());
    ValueRange& range = ranges.ranges[v];
    range.min = first ? *lo : std::min(range.min, *lo);
    range.max = first ? *hi : std::max(range.max, *hi);
  }
}

std::string SerializeValueRanges(const ValueRanges& ranges) {
  std::ostringstream out;
  out << kRangesHeader << ' ' << kRangesVersion << ' ' << ranges.ranges.size() << '\n';
  out.precision(9);  // round-trips a float exactly
  for (const ValueRange& range : ranges.ranges) out << range.min << ' ' << range.max << '\n';
  return out.str();
}

core::StatusOr<ValueRanges> ParseValueRanges(const std::string& text) {
  std::istringstream in(text);
  std::string header;
  int version = 0;
  std::size_t count = 0;
  if (!(in >> header >> version >> count) || header != kRangesHeader || version != kRangesVersion) {
    return absl::InvalidArgumentError(
        absl::StrCat("not a version ", kRangesVersion, " value ranges file"));
  }
  ValueRanges ranges;
  ranges.ranges.resize(count);
  for (std::size_t v = 0; v < count; ++v) {
    ValueRange& range = ranges.ranges[v];
    if (!(in >> range.min >> range.max) || !std::isfinite(range.min) || !std::isfinite(range.max) ||
        range.min > range.max) {
      return absl::InvalidArgumentError(absl::StrCat("value ranges: bad range for value ", v));
    }
  }
  return ranges;
}

core::StatusOr<ValueRanges> LoadValueRanges(const std::filesystem::path& path,
                                            const FlatModel& model) {
  const std::string rerun = "; run scripts/setup to calibrate it again";
  std::ifstream file(path);
  if (!file) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot read the value ranges ", path.string(), rerun));
  }
  std::ostringstream text;
  text << file.rdbuf();
  auto ranges = ParseValueRanges(text.str());
  if (!ranges.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat(path.string(), ": ", ranges.status().message(), rerun));
  }
  if (ranges->ranges.size() != model.layers.size() + 1) {
    return absl::FailedPreconditionError(absl::StrCat(path.string(), " has ", ranges->ranges.size(),
                                                      " ranges for a model of ",
                                                      model.layers.size() + 1, " values", rerun));
  }
  return ranges;
}

core::Status SaveValueRanges(const ValueRanges& ranges, const std::filesystem::path& path) {
  const std::filesystem::path partial = path.string() + ".partial";
  {
    std::ofstream file(partial, std::ios::trunc);
    file << SerializeValueRanges(ranges);
    if (!file.flush()) return absl::UnavailableError("cannot write " + partial.string());
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);  // readers never see half a file
  if (error)
    return absl::UnavailableError("cannot write " + path.string() + ": " + error.message());
  return absl::OkStatus();
}

}  // namespace pmf::nn
