#include "pmf/pose/far_people.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace pmf::pose {
namespace {

// A tile narrower or shorter than this [px] shows nobody worth a pass.
constexpr int kMinTileSide = 32;

bool Holds(const core::Box& box, float x, float y) {
  return x >= box.x && x <= box.x + box.width && y >= box.y && y <= box.y + box.height;
}

// `person` found in `tile` (its coordinates), moved into the frame's.
void ToFrame(const cv::Rect& tile, core::Person& person) {
  const auto dx = static_cast<float>(tile.x);
  const auto dy = static_cast<float>(tile.y);
  for (core::Keypoint& k : person.keypoints) {
    k.x += dx;
    k.y += dy;
  }
  person.bbox.x += dx;
  person.bbox.y += dy;
}

// Whether `box` (tile coordinates) comes within `margin` of an edge of
// `tile` that is not also the frame's.
bool CutByTileEdge(const core::Box& box, const cv::Rect& tile, cv::Size frame, int margin) {
  const auto m = static_cast<float>(margin);
  const bool left = tile.x > 0 && box.x <= m;
  const bool top = tile.y > 0 && box.y <= m;
  const bool right = tile.br().x < frame.width && box.x + box.width >= tile.width - m;
  const bool bottom = tile.br().y < frame.height && box.y + box.height >= tile.height - m;
  return left || top || right || bottom;
}

}  // namespace

core::Status FarPeopleConfig::Validate() const {
  if (tiles < 0 || tiles > 8) {
    return absl::InvalidArgumentError("pose.far_people_tiles must be in [0, 8]");
  }
  if (!(band_top >= 0.0f && band_bottom <= 1.0f && band_bottom - band_top >= 0.1f)) {
    return absl::InvalidArgumentError(
        "pose.far_people_band_top and _band_bottom must satisfy 0 <= top, top + 0.1 <= bottom <= "
        "1");
  }
  if (!(min_person_score >= 0.0f && min_person_score <= 1.0f)) {
    return absl::InvalidArgumentError("pose.far_people_min_person_score must be in [0, 1]");
  }
  if (!(same_person_overlap >= 0.0f && same_person_overlap <= 1.0f)) {
    return absl::InvalidArgumentError("pose.far_people_same_person_overlap must be in [0, 1]");
  }
  if (!(part_of_fraction > 0.0f && part_of_fraction <= 1.0f)) {
    return absl::InvalidArgumentError("pose.far_people_part_of_fraction must be in (0, 1]");
  }
  if (edge_margin_px < 0 || edge_margin_px > 64) {
    return absl::InvalidArgumentError("pose.far_people_edge_margin_px must be in [0, 64]");
  }
  return absl::OkStatus();
}

bool SamePerson(const core::Box& a, const core::Box& b, double min_overlap) {
  if (core::IntersectionOverUnion(a, b) >= min_overlap) return true;
  return Holds(a, b.x + b.width / 2, b.y + b.height / 2) &&
         Holds(b, a.x + a.width / 2, a.y + a.height / 2);
}

double ShareInside(const core::Box& part, const core::Box& whole) {
  const float w = std::min(part.x + part.width, whole.x + whole.width) - std::max(part.x, whole.x);
  const float h =
      std::min(part.y + part.height, whole.y + whole.height) - std::max(part.y, whole.y);
  const double area = static_cast<double>(part.width) * part.height;
  if (w <= 0 || h <= 0 || area <= 0) return 0.0;
  return static_cast<double>(w) * h / area;
}

std::vector<cv::Rect> FarPeopleTiles(cv::Size frame, cv::Size input,
                                     const FarPeopleConfig& config) {
  std::vector<cv::Rect> tiles;
  if (config.tiles == 0 || frame.width <= 0 || frame.height <= 0) return tiles;
  const int top = static_cast<int>(std::lround(config.band_top * frame.height));
  const int bottom = static_cast<int>(std::lround(config.band_bottom * frame.height));
  const int height = bottom - top;
  const double aspect = static_cast<double>(input.width) / input.height;
  const int width =
      std::min(frame.width, std::max(static_cast<int>(std::lround(height * aspect)),
                                     (frame.width + config.tiles - 1) / config.tiles));
  if (height < kMinTileSide || width < kMinTileSide) return tiles;
  // Spread evenly: the first at the left edge, the last at the right one; a
  // single tile in the middle.
  const int count = width == frame.width ? 1 : config.tiles;
  for (int i = 0; i < count; ++i) {
    const double step = count == 1 ? 0.0 : static_cast<double>(frame.width - width) / (count - 1);
    const int x = count == 1 ? (frame.width - width) / 2 : static_cast<int>(std::lround(i * step));
    tiles.emplace_back(x, top, width, height);
  }
  return tiles;
}

core::Status FindFarPeople(MoveNetDetector& detector, const cv::Mat& bgr,
                           const FarPeopleConfig& config, std::vector<core::Person>& people) {
  const MoveNetConfig& net = detector.config();
  const std::vector<cv::Rect> tiles =
      FarPeopleTiles(bgr.size(), cv::Size(net.input_width, net.input_height), config);
  std::vector<cv::Mat> crops;
  for (const cv::Rect& tile : tiles) crops.push_back(bgr(tile));
  PMF_ASSIGN_OR_RETURN(std::vector<std::vector<core::Person>> in_tiles, detector.DetectEach(crops));
  std::vector<core::Person> found;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    for (core::Person& person : in_tiles[t]) {
      if (person.score < config.min_person_score) continue;
      if (CutByTileEdge(person.bbox, tiles[t], bgr.size(), config.edge_margin_px)) continue;
      ToFrame(tiles[t], person);
      found.push_back(std::move(person));
    }
  }
  MergeFarPeople(std::move(found), config, people);
  return absl::OkStatus();
}

void MergeFarPeople(std::vector<core::Person> found, const FarPeopleConfig& config,
                    std::vector<core::Person>& people) {
  // The overlap of two tiles shows some people twice: the most confident first.
  std::stable_sort(found.begin(), found.end(),
                   [](const core::Person& a, const core::Person& b) { return a.score > b.score; });
  for (core::Person& candidate : found) {
    const bool known = std::any_of(people.begin(), people.end(), [&](const core::Person& p) {
      return SamePerson(p.bbox, candidate.bbox, config.same_person_overlap) ||
             ShareInside(candidate.bbox, p.bbox) >= config.part_of_fraction;
    });
    if (!known) people.push_back(std::move(candidate));
  }
}

}  // namespace pmf::pose
