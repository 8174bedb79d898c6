// Which detected person a labelled nose names, for the labelled-photo tests
// that match people by their nose.
#pragma once

#include <cmath>
#include <cstddef>

#include <opencv2/core.hpp>

#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline::testing {

// Index of the detected person whose nose is nearest `nose` and at most
// `tolerance_px` from it; -1 when there is none.
inline int NearestNose(const FrameAnalysis& analysis, cv::Point2f nose, double tolerance_px) {
  int found = -1;
  double nearest = tolerance_px;
  for (std::size_t i = 0; i < analysis.people.size(); ++i) {
    const core::Keypoint& seen = analysis.people[i].body.at(core::KeypointId::kNose);
    const double d = std::hypot(seen.x - nose.x, seen.y - nose.y);
    if (d <= nearest) {
      nearest = d;
      found = static_cast<int>(i);
    }
  }
  return found;
}

}  // namespace pmf::pipeline::testing
