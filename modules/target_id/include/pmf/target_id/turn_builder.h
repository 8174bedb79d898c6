// Builds an AppearanceModel frame by frame (appearance_model.h describes the
// method), keeping what the model needs instead of the frames: a recorded
// turn of 200 1080p frames with depth is ~2.9 GB of pixels, while the model
// needs the SIFT features of every frame (~80 KB each) and, for model_images
// of them, the grey box crop and its foreground mask (SimulateCurve shrinks
// them). Add cuts and extracts at once, so the caller can drop the frame.
//
// Which frames can become model images is not known until the turn ends, so
// Add keeps the region of every stride-th frame, at most 2 x model_images
// of them (losslessly PNG-compressed, so the model is the same as from the
// raw crops); when that is full it drops every other one and doubles the
// stride. A turn of up to 2 x model_images frames keeps every region and
// gets exactly AppearanceModel::Build's picks (paper 3.2 step 2: regular
// intervals); a longer one picks at regular intervals among the kept
// regions, spaced stride frames apart: the picks lie within one stride of
// the exact ones, the same directions for any turn recorded at a steady
// turning speed.
//
// bytes() is what it holds; AddWorkBytes and FinishWorkBytes bound what one
// Add or Finish allocates besides, so a caller can keep many builders within
// a memory budget (the server's following.max_turn_memory_mb).
//
// Not thread-safe; one builder per turn.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"
#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/sift_matcher.h"

namespace pmf::target_id {

struct Region;  // src/region.h

class TurnBuilder {
 public:
  // INVALID_ARGUMENT for a bad config.
  static core::StatusOr<TurnBuilder> Create(const AppearanceModelConfig& config);

  // Cuts the frame's box (foreground by depth), extracts its SIFT features
  // and keeps them (and, see above, maybe the region). INVALID_ARGUMENT
  // naming "turn frame <i>" for a bad frame (see TurnFrame); the builder is
  // then unchanged and may take further frames.
  core::Status Add(const TurnFrame& frame);

  // The model, by the same steps as AppearanceModel::Build: the picked
  // frames with min_features keypoints, their threshold curves, the
  // representatives against the second sequence. INVALID_ARGUMENT for no
  // frames or no usable model image. Consumes the builder.
  core::StatusOr<AppearanceModel> Finish() &&;

  int frames() const { return static_cast<int>(frames_.size()); }  // added so far
  int kept_regions() const { return static_cast<int>(regions_.size()); }
  int stride() const { return stride_; }         // of the kept regions [frames]
  std::int64_t bytes() const { return bytes_; }  // [byte] held: features and kept regions

  // [byte] the most one Add of a frame of `size` allocates beyond bytes()
  // at once, the frame itself not included: the grey crop and mask, SIFT's
  // scale space, the kept features and compressed region.
  static std::int64_t AddWorkBytes(cv::Size size, const AppearanceModelConfig& config);
  // [byte] the most Finish allocates beyond bytes() at once (one kept region
  // restored and its threshold curve simulated).
  std::int64_t FinishWorkBytes() const;

 private:
  struct FrameRecord {
    Features features;
    cv::Size size;  // [px] of the box crop
  };
  struct KeptRegion {
    int frame = 0;                   // turn frame index
    std::vector<std::uint8_t> gray;  // PNG of Region::gray
    std::vector<std::uint8_t> mask;  // PNG of Region::mask
  };

  explicit TurnBuilder(const AppearanceModelConfig& config) : config_(config) {}
  core::Status Keep(int frame, const Region& region);
  void Thin();
  core::StatusOr<std::vector<ModelImage>> ModelImages() const;
  std::vector<Features> SecondSequence(const std::vector<int>& picked) const;

  AppearanceModelConfig config_;
  std::vector<FrameRecord> frames_;
  std::vector<KeptRegion> regions_;  // in turn order, frames 0, stride, 2 x stride, ...
  int stride_ = 1;
  std::int64_t bytes_ = 0;
};

}  // namespace pmf::target_id
