// CenterNet-style decoding of MoveNet MultiPose heads into people.
// Pure function of the head tensors: no OpenCV dnn, testable on hand-made maps.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"

namespace pmf::pose {

struct DecoderConfig {
  // A local maximum (5x5, as in the original graph) of the person-centre
  // heatmap above this is a person candidate.
  float min_center_score = 0.1f;  // [0, 1]
  // A keypoint counts toward the person score when its score is above this;
  // 0.127 is the original graph's constant (Greater_1).
  float keypoint_vote_threshold = 0.127f;  // [0, 1]
  // People whose score (centre score x mean of the voting keypoint scores, the
  // original graph's formula) is below this are dropped. TF Hub's MoveNet
  // demo draws people above 0.2; 0.15 keeps small, far people.
  float min_person_score = 0.1f;  // [0, 1]
  int max_people = 0;             // 0 = no cap (the original graph stops at 6)
  // Second chance for people whose centre peak merged with a neighbour's (a
  // hug, a shoulder behind a shoulder): a nose heatmap peak above this that no
  // decoded person explains seeds a person at the centre-map cell whose
  // regressed nose lands nearest to it. 0 disables. Not in the original graph.
  float orphan_nose_score = 0.3f;  // [0, 1]
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_center_score", min_center_score);
    f("keypoint_vote_threshold", keypoint_vote_threshold);
    f("min_person_score", min_person_score);
    f("max_people", max_people);
    f("orphan_nose_score", orphan_nose_score);
  }
  core::Status Validate() const;
};

// Head tensors for one image, all on the same stride-4 grid of rows x cols.
// Each is CV_32F, continuous, channel-major (C x rows x cols) as a 2-D Mat of
// C rows and rows*cols columns.
struct HeadTensors {
  int rows = 0;
  int cols = 0;
  cv::Mat centre;            // 1 ch, sigmoid applied
  cv::Mat keypoint_heatmap;  // 17 ch, sigmoid applied
  cv::Mat keypoint_regress;  // 34 ch: (dy, dx) per keypoint from the centre [cells]
  cv::Mat keypoint_offset;   // 34 ch: (dy, dx) sub-cell refinement [cells]
  cv::Mat box_scale;         // 2 ch: (h, w) [cells]
  cv::Mat box_offset;        // 2 ch: (dy, dx) of the centre [cells]
};

// People in network-input pixels, most confident first. As in the original
// graph, pixel = (cell + offset) * input_size / grid_size. Keypoints 0..16 are
// filled; the neck (17) is left for the caller to derive.
core::StatusOr<std::vector<core::Person>> DecodePeople(const HeadTensors& heads,
                                                       const DecoderConfig& config, int input_width,
                                                       int input_height);

}  // namespace pmf::pose
