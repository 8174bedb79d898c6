#include "pmf/target_id/turn_builder.h"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "model_building.h"
#include "pmf/target_id/representatives.h"
#include "region.h"

namespace pmf::target_id {
namespace {

// Regions kept per model image: after a thinning half of them remain, still
// one per pick (see turn_builder.h).
constexpr int kKeptPerModelImage = 2;

// [byte/px of the region] OpenCV 4.6 SIFT's scale space (sift.dispatch.cpp):
// the region doubled in size (firstOctave -1, so 4 float pixels per pixel),
// 6 Gaussian and 5 difference-of-Gaussian float images per octave, each
// octave a quarter of the last: 11 x 16 B x 4/3 = 235 B; 15 more for the
// keypoints and descriptors of every detection before the strongest
// max_features are kept. 1080p: ~520 MB while one frame is extracted.
constexpr std::int64_t kSiftBytesPerPixel = 250;
// [byte/px] grey crop + mask, and their PNGs at worst (incompressible).
constexpr std::int64_t kRegionBytesPerPixel = 2;
constexpr std::int64_t kPngBytesPerPixel = 2;

// zlib's fastest level: a 1080p crop in ~20 ms next to ~1 s of SIFT; the
// mask, one blob, shrinks ~100x, a photo's grey ~1.5-2x.
constexpr int kPngCompression = 1;

std::int64_t FeatureBytes(const Features& features) {
  return static_cast<std::int64_t>(features.keypoints.capacity() * sizeof(cv::KeyPoint)) +
         static_cast<std::int64_t>(features.descriptors.total() * features.descriptors.elemSize());
}

std::int64_t MaxFeatureBytes(const MatchConfig& config) {
  return static_cast<std::int64_t>(config.max_features) *
         static_cast<std::int64_t>(sizeof(cv::KeyPoint) + kSiftDescriptorSize * sizeof(float));
}

std::int64_t Pixels(cv::Size size) {
  return static_cast<std::int64_t>(size.width) * static_cast<std::int64_t>(size.height);
}

core::StatusOr<std::vector<std::uint8_t>> Png(const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, kPngCompression})) {
    return absl::InternalError("cannot PNG-compress a turn region");
  }
  bytes.shrink_to_fit();
  return bytes;
}

core::StatusOr<cv::Mat> FromPng(const std::vector<std::uint8_t>& bytes) {
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.type() != CV_8UC1) {
    return absl::InternalError("cannot restore a turn region from its PNG");
  }
  return image;
}

}  // namespace

core::StatusOr<TurnBuilder> TurnBuilder::Create(const AppearanceModelConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  return TurnBuilder(config);
}

std::int64_t TurnBuilder::AddWorkBytes(cv::Size size, const AppearanceModelConfig& config) {
  return Pixels(size) * (kRegionBytesPerPixel + kSiftBytesPerPixel + kPngBytesPerPixel) +
         MaxFeatureBytes(config.match);
}

std::int64_t TurnBuilder::FinishWorkBytes() const {
  std::int64_t largest = 0;
  for (const FrameRecord& frame : frames_) largest = std::max(largest, Pixels(frame.size));
  // One model image at a time (model_building.cc MakeModelImage): SIFT on the
  // whole region for the keypoint pool and again for the unshrunk view, the
  // simulated views' features, the pool.
  const auto feature_bytes = [](int count) {
    return static_cast<std::int64_t>(count) *
           static_cast<std::int64_t>(sizeof(cv::KeyPoint) + kSiftDescriptorSize * sizeof(float));
  };
  const auto views = static_cast<int>(config_.threshold_distances_m.size());
  return largest * (2 * kRegionBytesPerPixel + kSiftBytesPerPixel) +
         feature_bytes(views * config_.match.max_input_features + kModelKeypointPool) +
         MaxFeatureBytes(config_.match);
}

core::Status TurnBuilder::Add(const TurnFrame& frame) {
  const int index = frames();
  try {
    auto region = CutRegion(frame.bgr, frame.depth_m, frame.box, config_.foreground_depth_m,
                            config_.foreground_tolerance_m);
    if (!region.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("turn frame ", index, ": ", region.status().message()));
    }
    // The second sequence (representatives, eq. 2) needs the frame as a rough
    // view only: max_features strongest, not a candidate's max_input_features,
    // keeps a 720-frame turn's held features at ~58 MB.
    PMF_ASSIGN_OR_RETURN(Features features,
                         ExtractFeatures(region->gray, region->mask, config_.match.max_features));
    if (index % stride_ == 0) {
      if (static_cast<int>(regions_.size()) >= kKeptPerModelImage * config_.model_images) Thin();
      if (index % stride_ == 0) PMF_RETURN_IF_ERROR(Keep(index, *region));
    }
    bytes_ += FeatureBytes(features);
    frames_.push_back({std::move(features), region->gray.size()});
    return absl::OkStatus();
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("building the appearance model failed: ", e.what()));
  }
}

core::Status TurnBuilder::Keep(int frame, const Region& region) {
  KeptRegion kept;
  kept.frame = frame;
  PMF_ASSIGN_OR_RETURN(kept.gray, Png(region.gray));
  PMF_ASSIGN_OR_RETURN(kept.mask, Png(region.mask));
  bytes_ += static_cast<std::int64_t>(kept.gray.size() + kept.mask.size());
  regions_.push_back(std::move(kept));
  return absl::OkStatus();
}

// Keeps the regions at even positions (frames 0, 2 x stride, ...): the
// kept ones stay regularly spaced, at twice the stride.
void TurnBuilder::Thin() {
  std::vector<KeptRegion> kept;
  for (std::size_t i = 0; i < regions_.size(); ++i) {
    if (i % 2 == 0) {
      kept.push_back(std::move(regions_[i]));
    } else {
      bytes_ -= static_cast<std::int64_t>(regions_[i].gray.size() + regions_[i].mask.size());
    }
  }
  regions_ = std::move(kept);
  stride_ *= 2;
}

core::StatusOr<AppearanceModel> TurnBuilder::Finish() && {
  if (frames_.empty()) return absl::InvalidArgumentError("the turn has no frames");
  try {
    AppearanceModel model;
    model.config_ = config_;
    model.turn_frames_ = frames();
    std::vector<int> picked;
    for (int position : PickFrames(kept_regions(), config_.model_images)) {
      picked.push_back(regions_[position].frame);
    }
    PMF_ASSIGN_OR_RETURN(model.images_, ModelImages());
    std::vector<Features> sequence = SecondSequence(picked);
    const bool self = sequence.empty();  // every frame is a model image
    if (self) {
      for (const ModelImage& image : model.images_) sequence.push_back(image.features);
    }
    PMF_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> matches,
                         MatchMatrix(model.images_, sequence, config_.match, self));
    model.representatives_ = SelectRepresentatives(matches, config_.representatives);
    return model;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("building the appearance model failed: ", e.what()));
  }
}

// The picked frames (regularly spaced among the kept regions) with
// min_features keypoints, each with its threshold curve.
core::StatusOr<std::vector<ModelImage>> TurnBuilder::ModelImages() const {
  const std::vector<int> positions = PickFrames(kept_regions(), config_.model_images);
  std::vector<ModelImage> images;
  for (int position : positions) {
    const KeptRegion& kept = regions_[position];
    Region region;
    PMF_ASSIGN_OR_RETURN(region.gray, FromPng(kept.gray));
    PMF_ASSIGN_OR_RETURN(region.mask, FromPng(kept.mask));
    PMF_ASSIGN_OR_RETURN(std::optional<ModelImage> image,
                         MakeModelImage(region, kept.frame, config_));
    if (image) images.push_back(*std::move(image));
  }
  if (images.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "no usable model image: none of the ", positions.size(), " picked turn frames has ",
        config_.min_features, " SIFT keypoints on the person (is the turn at ",
        config_.foreground_depth_m, " m, with texture on the clothing?)"));
  }
  return images;
}

// Features of the turn frames not picked as model images (paper 3.4.1's
// "another image sequence" of a turn). `picked` is in turn order.
std::vector<Features> TurnBuilder::SecondSequence(const std::vector<int>& picked) const {
  std::vector<Features> sequence;
  std::size_t next_picked = 0;
  for (int f = 0; f < frames(); ++f) {
    if (next_picked < picked.size() && picked[next_picked] == f) {
      ++next_picked;
      continue;
    }
    sequence.push_back(frames_[f].features);
  }
  return sequence;
}

}  // namespace pmf::target_id
