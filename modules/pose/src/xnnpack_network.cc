#include "pmf/pose/xnnpack_network.h"

#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "pmf/nn/split_wide_blocks.h"

namespace pmf::pose {
namespace {

// MoveNet's wide 6x8 blocks are split to fit half this EPYC's 1 MB L2
// (512 KiB: 3-6 pieces each, nn::SplitWideBlocks): the GEMM streams a
// layer's packed weights once per 7-row tile, from L3 when they do not fit;
// split, the float32 network ran 1-3.5 % faster (docs/pose-network.md).
// The split model replaces the loaded one, so it costs no memory.
constexpr std::size_t kSplitWeightsAboveBytes = std::size_t{512} << 10;

core::StatusOr<std::array<std::size_t, kNumHeads>> FindHeads(const nn::FlatModel& model,
                                                             const std::string& path) {
  std::array<std::size_t, kNumHeads> indices{};
  for (std::size_t h = 0; h < kHeadNames.size(); ++h) {
    std::size_t k = 0;
    while (k < model.outputs.size() && model.outputs[k].name != kHeadNames[h]) ++k;
    if (k == model.outputs.size()) {
      return absl::FailedPreconditionError(absl::StrCat("pose model ", path, " has no output ",
                                                        std::string(kHeadNames[h]),
                                                        "; run scripts/setup to convert it again"));
    }
    indices[h] = k;
  }
  if (model.input_channels != 3) {
    return absl::FailedPreconditionError(
        absl::StrCat("pose model ", path, " takes ", model.input_channels,
                     " channels, not RGB; run scripts/setup to convert it again"));
  }
  return indices;
}

// MoveNet's own pre-processing, x / 127.5 - 1, for every 8-bit value.
const std::array<float, 256>& NormalisedValues() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> values{};
    for (int v = 0; v < 256; ++v) values[v] = static_cast<float>(v * kInputScale + kInputOffset);
    return values;
  }();
  return table;
}

}  // namespace

std::string ValueRangesPathNextTo(const std::string& flat_path) {
  return std::filesystem::path(flat_path).replace_extension(".ranges").string();
}

void FillNetworkInput(const cv::Mat& letterboxed_bgr, float* nhwc) {
  const std::array<float, 256>& normalised = NormalisedValues();
  float* out = nhwc;
  for (int y = 0; y < letterboxed_bgr.rows; ++y) {
    const uchar* pixel = letterboxed_bgr.ptr<uchar>(y);
    for (int x = 0; x < letterboxed_bgr.cols; ++x, pixel += 3, out += 3) {
      out[0] = normalised[pixel[2]];
      out[1] = normalised[pixel[1]];
      out[2] = normalised[pixel[0]];
    }
  }
}

core::StatusOr<std::unique_ptr<XnnpackNetwork>> XnnpackNetwork::Create(const std::string& flat_path,
                                                                       cv::Size input_size,
                                                                       int num_threads) {
  return Create(flat_path, input_size, num_threads, XnnpackPrecision{});
}

core::StatusOr<std::unique_ptr<XnnpackNetwork>> XnnpackNetwork::Create(
    const std::string& flat_path, cv::Size input_size, int num_threads,
    const XnnpackPrecision& precision) {
  PMF_ASSIGN_OR_RETURN(nn::FlatModel model, nn::LoadFlatModel(flat_path));
  PMF_ASSIGN_OR_RETURN(const auto head_outputs, FindHeads(model, flat_path));
  std::optional<nn::ValueRanges> ranges;
  if (precision.int8) {
    const std::string path = precision.value_ranges_path.empty() ? ValueRangesPathNextTo(flat_path)
                                                                 : precision.value_ranges_path;
    PMF_ASSIGN_OR_RETURN(ranges, nn::LoadValueRanges(path, model));
  }
  // Split once here rather than in every graph (XnnpackGraphOptions), so a
  // network holds one copy of its weights whatever input sizes it compiles
  // for. int8 graphs quantise the unsplit layers; pmf's pointwise kernels
  // read each panel of weights once per core and ran slower split (6.41
  // against 6.11 ms median, pmf-pose-layers --pointwise --threads 2).
  if (!precision.int8 && !nn::XnnpackGraph::PointwiseKernelsRun(model) &&
      kSplitWeightsAboveBytes > 0) {
    model = nn::SplitWideBlocks(model, kSplitWeightsAboveBytes);
  }
  PMF_ASSIGN_OR_RETURN(nn::XnnpackThreadpool threadpool, nn::MakeXnnpackThreadpool(num_threads));
  auto network = std::unique_ptr<XnnpackNetwork>(
      new XnnpackNetwork(std::make_shared<const nn::FlatModel>(std::move(model)),
                         std::move(threadpool), head_outputs));
  network->int8_ranges_ = std::move(ranges);
  PMF_RETURN_IF_ERROR(network->Compile(input_size));
  return network;
}

core::Status XnnpackNetwork::Compile(cv::Size input_size) {
  if (input_size.width <= 0 || input_size.height <= 0 || input_size.width % kInputMultiple != 0 ||
      input_size.height % kInputMultiple != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("XNNPACK pose input must be multiples of 32, got ", input_size.width, "x",
                     input_size.height));
  }
  graph_.reset();  // release the old runtime's memory before packing a new one
  graph_size_ = {};
  nn::XnnpackGraphOptions options;
  if (int8_ranges_.has_value()) options.int8_ranges = &*int8_ranges_;
  options.pointwise_kernels = true;  // float32 only; see nn::XnnpackGraphOptions
  PMF_ASSIGN_OR_RETURN(
      graph_,
      nn::XnnpackGraph::Create(model_, static_cast<std::uint32_t>(input_size.height),
                               static_cast<std::uint32_t>(input_size.width), threadpool_, options));
  graph_size_ = input_size;
  return absl::OkStatus();
}

core::StatusOr<HeadTensors> XnnpackNetwork::Run(const cv::Mat& letterboxed_bgr) {
  if (letterboxed_bgr.empty() || letterboxed_bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("pose network needs a non-empty 8-bit BGR image");
  }
  if (graph_ == nullptr || letterboxed_bgr.size() != graph_size_) {
    PMF_RETURN_IF_ERROR(Compile(letterboxed_bgr.size()));
  }
  FillNetworkInput(letterboxed_bgr, graph_->input());
  PMF_RETURN_IF_ERROR(graph_->Invoke());
  try {
    return CollectHeads();
  } catch (const cv::Exception& e) {  // cv::transpose allocates
    return absl::InternalError(std::string("pose heads (XNNPACK) could not be copied: ") +
                               e.what());
  }
}

// NHWC outputs -> channel-major C x (rows*cols) mats (a one-channel head is
// already channel-major: viewed, not copied).
HeadTensors XnnpackNetwork::CollectHeads() {
  for (std::size_t h = 0; h < kNumHeads; ++h) {
    const std::size_t k = head_outputs_[h];
    const nn::FlatShape& shape = graph_->output_shape(k);
    const cv::Mat nhwc(static_cast<int>(shape.height * shape.width),
                       static_cast<int>(shape.channels), CV_32F,
                       const_cast<float*>(graph_->output(k)));
    if (shape.channels == 1) {
      heads_[h] = nhwc.reshape(1, 1);
    } else {
      cv::transpose(nhwc, heads_[h]);
    }
  }
  const nn::FlatShape& grid = graph_->output_shape(head_outputs_[0]);
  return HeadsInOrder(static_cast<int>(grid.height), static_cast<int>(grid.width), heads_);
}

}  // namespace pmf::pose
