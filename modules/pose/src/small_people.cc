#include "pmf/pose/small_people.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace pmf::pose {
namespace {

// A detection in a crop overlapping the original box less than this is
// somebody else (a neighbour inside the crop).
constexpr double kMinOverlap = 0.3;

// One small person's crop and where it goes in a pass's input.
struct Cell {
  std::size_t person = 0;  // index into `people`
  cv::Rect crop;           // [px] in the frame
  cv::Rect area;           // [px] in the network input
};

// The crop around `box`: `context` box heights tall, at least `min_aspect`
// times as wide as tall, clipped to the image.
cv::Rect CropAround(const core::Box& box, cv::Size image, double min_aspect, double context) {
  const double height = std::max(1.0, box.height * context);
  const double width = std::max(height * min_aspect, box.width * 1.2);
  const double cx = box.x + box.width / 2.0;
  const double cy = box.y + box.height / 2.0;
  const cv::Rect wanted(static_cast<int>(std::floor(cx - width / 2)),
                        static_cast<int>(std::floor(cy - height / 2)),
                        static_cast<int>(std::ceil(width)), static_cast<int>(std::ceil(height)));
  return wanted & cv::Rect(0, 0, image.width, image.height);
}

// Crops scaled to fit the input (as a letterbox would) and laid side by side,
// left to right, a new pass when the next one does not fit.
std::vector<std::vector<Cell>> LayOutPasses(const std::vector<core::Person>& people,
                                            const std::vector<std::size_t>& small, cv::Size frame,
                                            cv::Size input, const SmallPeopleConfig& config) {
  // Whole pixels: three 85 px cells fit 256, three of 85.33 rounded would not.
  const double min_aspect = static_cast<double>(input.width / config.crops_per_pass) / input.height;
  std::vector<std::vector<Cell>> passes;
  int cursor = input.width;  // x of the next cell in the last pass
  for (const std::size_t i : small) {
    const cv::Rect crop = CropAround(people[i].bbox, frame, min_aspect, config.context);
    if (crop.width < 8 || crop.height < 8) continue;
    const double scale = std::min(static_cast<double>(input.width) / crop.width,
                                  static_cast<double>(input.height) / crop.height);
    const int width = std::clamp(static_cast<int>(crop.width * scale), 1, input.width);
    const int height =
        std::clamp(static_cast<int>(std::lround(crop.height * scale)), 1, input.height);
    if (cursor + width > input.width) {
      passes.emplace_back();
      cursor = 0;
    }
    passes.back().push_back(
        {i, crop, cv::Rect(cursor, (input.height - height) / 2, width, height)});
    cursor += width;
  }
  return passes;
}

// `person` found in a pass's input, moved into the frame through `cell`.
void ToFrame(const Cell& cell, core::Person& person) {
  const double sx = static_cast<double>(cell.crop.width) / cell.area.width;
  const double sy = static_cast<double>(cell.crop.height) / cell.area.height;
  auto x = [&](float v) { return static_cast<float>(cell.crop.x + (v - cell.area.x) * sx); };
  auto y = [&](float v) { return static_cast<float>(cell.crop.y + (v - cell.area.y) * sy); };
  for (core::Keypoint& k : person.keypoints) {
    k.x = x(k.x);
    k.y = y(k.y);
  }
  person.bbox = {x(person.bbox.x), y(person.bbox.y), static_cast<float>(person.bbox.width * sx),
                 static_cast<float>(person.bbox.height * sy)};
}

// The cell a detection in the pass's input belongs to: the one holding its
// box centre.
const Cell* CellOf(const std::vector<Cell>& pass, const core::Box& box) {
  const float cx = box.x + box.width / 2;
  for (const Cell& cell : pass) {
    if (cx >= static_cast<float>(cell.area.x) && cx < static_cast<float>(cell.area.br().x)) {
      return &cell;
    }
  }
  return nullptr;
}

}  // namespace

core::Status SmallPeopleConfig::Validate() const {
  if (max_people < 0) return absl::InvalidArgumentError("small_people.max_people must be >= 0");
  if (!(max_input_height_px >= 0.0f)) {
    return absl::InvalidArgumentError("small_people.max_input_height_px must be >= 0");
  }
  if (crops_per_pass < 1 || crops_per_pass > 8) {
    return absl::InvalidArgumentError("small_people.crops_per_pass must be in [1, 8]");
  }
  if (!(context >= 1.0f && context <= 10.0f)) {
    return absl::InvalidArgumentError("small_people.context must be in [1, 10]");
  }
  return absl::OkStatus();
}

std::vector<std::size_t> SmallPeople(const MoveNetConfig& net, cv::Size frame,
                                     const SmallPeopleConfig& config,
                                     const std::vector<core::Person>& people) {
  std::vector<std::size_t> small;
  if (config.max_people == 0 || frame.width <= 0 || frame.height <= 0) return small;
  // Letterboxing scales the frame by the smaller ratio (letterbox.h).
  const double scale = std::min(static_cast<double>(net.input_width) / frame.width,
                                static_cast<double>(net.input_height) / frame.height);
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (people[i].bbox.height * scale < config.max_input_height_px) small.push_back(i);
  }
  std::sort(small.begin(), small.end(), [&](std::size_t a, std::size_t b) {
    return people[a].bbox.height < people[b].bbox.height;
  });
  if (small.size() > static_cast<std::size_t>(config.max_people)) {
    small.resize(static_cast<std::size_t>(config.max_people));
  }
  return small;
}

core::StatusOr<std::vector<bool>> LookAgainAt(MoveNetDetector& detector, const cv::Mat& bgr,
                                              const SmallPeopleConfig& config,
                                              const std::vector<std::size_t>& which,
                                              std::vector<core::Person>& people) {
  std::vector<bool> found_again(which.size(), false);
  const MoveNetConfig& net = detector.config();
  const cv::Size input(net.input_width, net.input_height);
  const std::vector<std::vector<Cell>> passes =
      LayOutPasses(people, which, bgr.size(), input, config);
  std::vector<cv::Mat> mosaics;
  for (const std::vector<Cell>& pass : passes) {
    // Exactly the input's size: the detector's letterbox leaves it as it is.
    cv::Mat& mosaic = mosaics.emplace_back(input, CV_8UC3, cv::Scalar::all(0));
    for (const Cell& cell : pass) {
      const int interpolation =
          cell.area.width < cell.crop.width ? cv::INTER_AREA : cv::INTER_LINEAR;
      cv::resize(bgr(cell.crop), mosaic(cell.area), cell.area.size(), 0, 0, interpolation);
    }
  }
  PMF_ASSIGN_OR_RETURN(std::vector<std::vector<core::Person>> found_per_pass,
                       detector.DetectEach(mosaics));
  for (std::size_t p = 0; p < passes.size(); ++p) {
    const std::vector<Cell>& pass = passes[p];
    std::vector<core::Person>& found = found_per_pass[p];
    // Per cell, the detection overlapping its person's first box most.
    std::vector<std::pair<double, const core::Person*>> best(pass.size(), {kMinOverlap, nullptr});
    for (core::Person& candidate : found) {
      const Cell* cell = CellOf(pass, candidate.bbox);
      if (cell == nullptr) continue;
      ToFrame(*cell, candidate);
      const double overlap = core::IntersectionOverUnion(candidate.bbox, people[cell->person].bbox);
      auto& [best_overlap, best_person] = best[static_cast<std::size_t>(cell - pass.data())];
      if (overlap >= best_overlap) {
        best_overlap = overlap;
        best_person = &candidate;
      }
    }
    for (std::size_t c = 0; c < pass.size(); ++c) {
      if (best[c].second == nullptr) continue;
      people[pass[c].person] = *best[c].second;
      const auto at = std::find(which.begin(), which.end(), pass[c].person);
      found_again[static_cast<std::size_t>(at - which.begin())] = true;
    }
  }
  return found_again;
}

core::Status LookAgainAtSmallPeople(MoveNetDetector& detector, const cv::Mat& bgr,
                                    const SmallPeopleConfig& config,
                                    std::vector<core::Person>& people) {
  const std::vector<std::size_t> small = SmallPeople(detector.config(), bgr.size(), config, people);
  if (small.empty()) return absl::OkStatus();
  return LookAgainAt(detector, bgr, config, small, people).status();
}

}  // namespace pmf::pose
