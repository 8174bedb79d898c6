// People found against labelled people (tools/labels/vtest_people.txt): the
// scoring pmf-eval-people prints and tests/pipeline/people_found_test.cc
// asserts, so both count the same way.
//
// Matching: a found person and a labelled one are the same when their boxes
// overlap by intersection over union >= 0.3 or each box holds the other's
// centre (pose::SamePerson); pairs are taken best overlap first, one to one.
//   recall        = labelled people matched / labelled people
//   false people  = found people matching nobody labelled (and no "ignore"
//                   box: somebody too small or too hidden to count) /
//                   found people not on an "ignore" box
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::eval {

// Half A (tuning): frames before this; half B (held out): the rest. The
// split written in the label file's header.
inline constexpr int kPeopleSplitFrame = 400;

struct PeopleLabel {
  bool counted = true;  // "person"; false: "ignore"
  core::Box box;
};

// Frame index -> its labels; empty when the file cannot be read.
std::map<int, std::vector<PeopleLabel>> ReadPeopleLabels(const std::string& path);

struct PeopleTally {
  int frames = 0;
  int labelled = 0;      // counted people labelled
  int matched = 0;       // of them found
  int found = 0;         // found people not on an ignore box
  int false_people = 0;  // of them matching nobody
  // Lower edge [px] of a labelled-height band -> (matched, labelled).
  std::map<int, std::pair<int, int>> by_height;
  std::vector<double> pose_ms;  // [ms] the pose stages of each frame
  // "frame N missed/false x y w h" lines, for --verbose.
  std::vector<std::string> notes;

  double Recall() const { return labelled == 0 ? 0.0 : static_cast<double>(matched) / labelled; }
  double FalseShare() const { return found == 0 ? 0.0 : static_cast<double>(false_people) / found; }
};

// Adds one frame's found boxes, scored against its labels, to `tally`.
void ScorePeople(int frame, const std::vector<PeopleLabel>& labels,
                 const std::vector<core::Box>& found, PeopleTally& tally);

// Runs `pipeline` (pose stages only) on every labelled frame of `video`;
// [0] = half A, [1] = half B. `runs` analyses per frame, the median pose time
// kept. An error when the video cannot be read or an analysis fails.
core::StatusOr<std::array<PeopleTally, 2>> EvaluatePeopleFound(
    pipeline::Pipeline& pipeline, const std::string& video,
    const std::map<int, std::vector<PeopleLabel>>& labels, int runs);

// "half A ...: recall m/n = x %, false people f/k = y %, ..." and the recall
// per labelled height, two lines.
std::string FormatPeopleTally(const std::string& name, const PeopleTally& tally);

double MedianOf(std::vector<double> values);

}  // namespace pmf::eval
