#include "pmf/pose/small_people.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pmf::pose {
namespace {

// A detection in a crop overlapping the original box less than this is
// somebody else (a neighbour inside the crop).
constexpr double kMinOverlap = 0.3;

// The crop around `box` with the network input's aspect ratio, clipped to the image.
cv::Rect CropAround(const core::Box& box, cv::Size image, double aspect, double context) {
  const double height = std::max(1.0, box.height * context);
  const double width = std::max(height * aspect, box.width * 1.2);
  const double cx = box.x + box.width / 2.0;
  const double cy = box.y + box.height / 2.0;
  const cv::Rect wanted(static_cast<int>(std::floor(cx - width / 2)),
                        static_cast<int>(std::floor(cy - height / 2)),
                        static_cast<int>(std::ceil(width)), static_cast<int>(std::ceil(height)));
  return wanted & cv::Rect(0, 0, image.width, image.height);
}

void Shift(core::Person& person, cv::Point offset) {
  for (core::Keypoint& k : person.keypoints) {
    k.x += static_cast<float>(offset.x);
    k.y += static_cast<float>(offset.y);
  }
  person.bbox.x += static_cast<float>(offset.x);
  person.bbox.y += static_cast<float>(offset.y);
}

}  // namespace

core::Status SmallPeopleConfig::Validate() const {
  if (max_people < 0) return absl::InvalidArgumentError("small_people.max_people must be >= 0");
  if (!(max_input_height_px >= 0.0f)) {
    return absl::InvalidArgumentError("small_people.max_input_height_px must be >= 0");
  }
  if (!(context >= 1.0f && context <= 10.0f)) {
    return absl::InvalidArgumentError("small_people.context must be in [1, 10]");
  }
  return absl::OkStatus();
}

core::Status LookAgainAtSmallPeople(MoveNetDetector& detector, const cv::Mat& bgr,
                                    const SmallPeopleConfig& config,
                                    std::vector<core::Person>& people) {
  if (config.max_people == 0 || people.empty()) return absl::OkStatus();
  const MoveNetConfig& net = detector.config();
  // Letterboxing scales the frame by the smaller ratio (letterbox.h).
  const double scale = std::min(static_cast<double>(net.input_width) / bgr.cols,
                                static_cast<double>(net.input_height) / bgr.rows);
  std::vector<std::size_t> small;
  for (std::size_t i = 0; i < people.size(); ++i) {
    if (people[i].bbox.height * scale < config.max_input_height_px) small.push_back(i);
  }
  std::sort(small.begin(), small.end(), [&](std::size_t a, std::size_t b) {
    return people[a].bbox.height < people[b].bbox.height;
  });
  if (small.size() > static_cast<std::size_t>(config.max_people)) {
    small.resize(static_cast<std::size_t>(config.max_people));
  }
  const double aspect = static_cast<double>(net.input_width) / net.input_height;
  for (const std::size_t i : small) {
    const cv::Rect crop = CropAround(people[i].bbox, bgr.size(), aspect, config.context);
    if (crop.width < 8 || crop.height < 8) continue;
    PMF_ASSIGN_OR_RETURN(std::vector<core::Person> found, detector.Detect(bgr(crop)));
    double best_overlap = kMinOverlap;
    core::Person* best = nullptr;
    for (core::Person& candidate : found) {
      Shift(candidate, crop.tl());
      const double overlap = core::IntersectionOverUnion(candidate.bbox, people[i].bbox);
      if (overlap >= best_overlap) {
        best_overlap = overlap;
        best = &candidate;
      }
    }
    if (best != nullptr) people[i] = *best;
  }
  return absl::OkStatus();
}

}  // namespace pmf::pose
