#include "people_found.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include <opencv2/videoio.hpp>

#include "pmf/pose/far_people.h"

namespace pmf::eval {
namespace {

// The matching rule's overlap (people_found.h).
constexpr double kMatchOverlap = 0.3;

// [px] lower edge of the labelled-height band `height` falls in.
int HeightBand(float height) {
  for (const int edge : {120, 90, 70, 55}) {
    if (height >= static_cast<float>(edge)) return edge;
  }
  return 40;
}

std::string Note(int frame, const char* what, const core::Box& b) {
  char line[96];
  std::snprintf(line, sizeof line, "frame %d %s %.0f %.0f %.0f %.0f", frame, what, b.x, b.y,
                b.width, b.height);
  return line;
}

}  // namespace

std::map<int, std::vector<PeopleLabel>> ReadPeopleLabels(const std::string& path) {
  std::map<int, std::vector<PeopleLabel>> frames;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    int frame = 0;
    std::string kind;
    PeopleLabel label;
    fields >> frame >> kind >> label.box.x >> label.box.y >> label.box.width >> label.box.height;
    if (!fields || (kind != "person" && kind != "ignore")) continue;
    label.counted = kind == "person";
    frames[frame].push_back(label);
  }
  return frames;
}

double MedianOf(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

void ScorePeople(int frame, const std::vector<PeopleLabel>& labels,
                 const std::vector<core::Box>& found, PeopleTally& tally) {
  struct Pair {
    double overlap;
    std::size_t label, person;
  };
  std::vector<Pair> pairs;
  for (std::size_t l = 0; l < labels.size(); ++l) {
    for (std::size_t f = 0; f < found.size(); ++f) {
      if (pose::SamePerson(labels[l].box, found[f], kMatchOverlap)) {
        pairs.push_back({core::IntersectionOverUnion(labels[l].box, found[f]), l, f});
      }
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.overlap > b.overlap; });
  std::vector<int> label_of(found.size(), -1);
  std::vector<bool> label_taken(labels.size(), false);
  for (const Pair& pair : pairs) {
    if (label_taken[pair.label] || label_of[pair.person] >= 0) continue;
    label_taken[pair.label] = true;
    label_of[pair.person] = static_cast<int>(pair.label);
  }
  ++tally.frames;
  for (std::size_t l = 0; l < labels.size(); ++l) {
    if (!labels[l].counted) continue;
    auto& band = tally.by_height[HeightBand(labels[l].box.height)];
    ++tally.labelled;
    ++band.second;
    if (label_taken[l]) {
      ++tally.matched;
      ++band.first;
    } else {
      tally.notes.push_back(Note(frame, "missed", labels[l].box));
    }
  }
  for (std::size_t f = 0; f < found.size(); ++f) {
    if (label_of[f] >= 0) {
      if (labels[static_cast<std::size_t>(label_of[f])].counted) ++tally.found;
      continue;
    }
    // Matched to nobody: somebody too small or hidden to count (an ignore
    // box, found once or twice) is neither a hit nor a false person.
    const bool on_ignore = std::any_of(labels.begin(), labels.end(), [&](const PeopleLabel& l) {
      return !l.counted && pose::SamePerson(l.box, found[f], kMatchOverlap);
    });
    if (on_ignore) continue;
    ++tally.found;
    ++tally.false_people;
    tally.notes.push_back(Note(frame, "false", found[f]));
  }
}

core::StatusOr<std::array<PeopleTally, 2>> EvaluatePeopleFound(
    pipeline::Pipeline& pipeline, const std::string& video,
    const std::map<int, std::vector<PeopleLabel>>& labels, int runs) {
  cv::VideoCapture capture(video);
  if (!capture.isOpened()) return absl::NotFoundError("cannot open " + video);
  pipeline::AnalyzeOptions options;
  options.features = pipeline::Features::PoseOnly();
  std::array<PeopleTally, 2> halves;
  cv::Mat frame;
  for (int index = 0; capture.read(frame); ++index) {
    const auto labelled = labels.find(index);
    if (labelled == labels.end()) continue;
    std::vector<double> ms;
    std::vector<core::Box> boxes;
    for (int run = 0; run < std::max(1, runs); ++run) {
      PMF_ASSIGN_OR_RETURN(const pipeline::FrameAnalysis analysis,
                           pipeline.Analyze(frame, options));
      double total = 0;
      for (const pipeline::StageTiming& timing : analysis.timings) {
        if (timing.stage.starts_with("pose")) total += timing.milliseconds;
      }
      ms.push_back(total);
      boxes.clear();
      for (const pipeline::PersonAnalysis& person : analysis.people) {
        boxes.push_back(person.body.bbox);
      }
    }
    PeopleTally& tally = halves[index < kPeopleSplitFrame ? 0 : 1];
    tally.pose_ms.push_back(MedianOf(ms));
    ScorePeople(index, labelled->second, boxes, tally);
  }
  return halves;
}

std::string FormatPeopleTally(const std::string& name, const PeopleTally& t) {
  char line[320];
  std::snprintf(line, sizeof line,
                "%s: %d frames, recall %d/%d = %.1f %%, false people %d/%d = %.1f %%, "
                "pose stages %.1f ms/frame (median)\n  recall by labelled height:",
                name.c_str(), t.frames, t.matched, t.labelled, 100.0 * t.Recall(), t.false_people,
                t.found, 100.0 * t.FalseShare(), MedianOf(t.pose_ms));
  std::string text = line;
  for (const auto& [edge, counts] : t.by_height) {
    std::snprintf(line, sizeof line, "  >= %d px %d/%d", edge, counts.first, counts.second);
    text += line;
  }
  return text;
}

}  // namespace pmf::eval
