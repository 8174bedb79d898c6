// A second look at people the network saw small. MoveNet Lightning reads a
// whole frame at 256x192: a walker 100 px tall in a 768x576 frame is 33 px in
// the network's input, and his legs come back folded (tests/pipeline: walkers
// in opencv's vtest.avi called "sitting"). Running the network again on a crop
// around such a person makes him several times larger in its input. Running
// the whole frame at a larger input instead found duplicate people and lost
// the legs of the near ones on the labelled photos. Crops of standing people
// are narrow, so several go side by side into one pass of the network.
#pragma once

#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/pose/movenet.h"

namespace pmf::pose {

struct SmallPeopleConfig {
  // People looked at again per frame, smallest first. 0 disables the second
  // look.
  int max_people = 3;
  // Crops side by side in one forward pass (~10 ms at 256x192): a crop is at
  // least 1/crops_per_pass of the input wide, wider when the person is. 3
  // fits a walker (box about 0.4 as wide as tall, 1.2 x that width with
  // context) at full input height; 1 = a pass per person, the crop as wide
  // as the input's aspect (the first version: 28 ms a vtest frame, 3 passes).
  int crops_per_pass = 3;
  // [px] a person whose box is shorter than this in the network's input is
  // small. 64 px = 16 heatmap cells: below that a thigh spans about 2 cells.
  float max_input_height_px = 64.0f;
  // The crop is this many box heights tall (and as wide as the network's
  // input aspect needs): context for the network's person centre.
  float context = 1.6f;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("max_people", max_people);
    f("crops_per_pass", crops_per_pass);
    f("max_input_height_px", max_input_height_px);
    f("context", context);
  }
  core::Status Validate() const;
};

// Indices into `people` (the detector's results on a frame of `frame`'s
// size) of those the network saw small, smallest first, at most
// config.max_people.
std::vector<std::size_t> SmallPeople(const MoveNetConfig& net, cv::Size frame,
                                     const SmallPeopleConfig& config,
                                     const std::vector<core::Person>& people);

// Replaces the keypoints and box of each person in `which` (indices into
// `people`) with those found in a crop around it: the detection in that
// crop's part of the pass whose box best overlaps the person's (intersection
// over union >= 0.3), else the person is left as it was. Per index of
// `which`, whether the look found the person (was replaced).
core::StatusOr<std::vector<bool>> LookAgainAt(MoveNetDetector& detector, const cv::Mat& bgr,
                                              const SmallPeopleConfig& config,
                                              const std::vector<std::size_t>& which,
                                              std::vector<core::Person>& people);

// LookAgainAt(SmallPeople(...)): every small person.
// `people` are the detector's results on `bgr`.
core::Status LookAgainAtSmallPeople(MoveNetDetector& detector, const cv::Mat& bgr,
                                    const SmallPeopleConfig& config,
                                    std::vector<core::Person>& people);

}  // namespace pmf::pose
