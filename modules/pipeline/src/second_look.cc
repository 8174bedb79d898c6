#include "pmf/pipeline/second_look.h"

#include <algorithm>
#include <cmath>

namespace pmf::pipeline {

double KeypointChange(const core::Person& then, const core::Person& now, float min_score) {
  const double height =
      std::max({1.0, static_cast<double>(then.bbox.height), static_cast<double>(now.bbox.height)});
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < core::kNumKeypoints; ++k) {
    const core::Keypoint& a = then.keypoints[k];
    const core::Keypoint& b = now.keypoints[k];
    if (a.score < min_score || b.score < min_score) continue;
    sum += std::hypot((b.x - now.bbox.x) - (a.x - then.bbox.x),
                      (b.y - now.bbox.y) - (a.y - then.bbox.y));
    ++count;
  }
  return count == 0 ? 0.0 : sum / count / height;
}

core::Person MovedLook(const SecondLook& last, const core::Person& now, float min_score) {
  // COCO's nose to the hips (0-12) and the neck (17): not the knees or ankles.
  constexpr std::size_t kUpperBody[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 17};
  double dx = 0.0, dy = 0.0;
  int count = 0;
  for (const std::size_t k : kUpperBody) {
    const core::Keypoint& a = last.whole_frame.keypoints[k];
    const core::Keypoint& b = now.keypoints[k];
    if (a.score < min_score || b.score < min_score) continue;
    dx += b.x - a.x;
    dy += b.y - a.y;
    ++count;
  }
  if (count > 0) {
    dx /= count;
    dy /= count;
  } else {
    const core::Box& then = last.whole_frame.bbox;
    dx = (now.bbox.x + now.bbox.width / 2) - (then.x + then.width / 2);
    dy = now.bbox.y - then.y;
  }
  core::Person moved = last.looked;
  for (core::Keypoint& k : moved.keypoints) {
    k.x += static_cast<float>(dx);
    k.y += static_cast<float>(dy);
  }
  moved.bbox.x += static_cast<float>(dx);
  moved.bbox.y += static_cast<float>(dy);
  moved.score = now.score;
  return moved;
}

bool NeedsSecondLook(const std::optional<SecondLook>& last, const core::Person& now,
                     const ReuseConfig& config, float min_score) {
  if (!last || config.second_look_every_frames == 0) return true;
  if (last->frames_since + 1 >= config.second_look_every_frames) return true;
  return KeypointChange(last->whole_frame, now, min_score) > config.second_look_max_keypoint_change;
}

namespace {

// Per small person, whether a look is due: any one due makes the pass run.
bool AnyNeedsLook(const std::vector<std::size_t>& small,
                  const std::vector<std::optional<SecondLook>>& last,
                  const std::vector<core::Person>& people, const ReuseConfig& config,
                  float min_score) {
  return std::any_of(small.begin(), small.end(), [&](std::size_t i) {
    return NeedsSecondLook(last[i], people[i], config, min_score);
  });
}

// For the next frame: every person's whole-frame box, with the look that
// holds for them after this frame.
void Remember(StreamMemory* memory, const std::vector<core::Person>& whole_frame,
              std::vector<std::optional<SecondLook>> looks, std::int64_t now_ms) {
  if (memory == nullptr) return;
  std::vector<StreamMemory::LookSeen> seen;
  seen.reserve(whole_frame.size());
  for (std::size_t i = 0; i < whole_frame.size(); ++i) {
    seen.push_back({whole_frame[i].bbox, std::move(looks[i])});
  }
  memory->RememberSecondLooks(std::move(seen), now_ms);
}

}  // namespace

core::StatusOr<SecondLookResult> RunSecondLook(pose::MoveNetDetector& detector, const cv::Mat& bgr,
                                               const pose::SmallPeopleConfig& config,
                                               const geometry::PostureConfig& posture,
                                               StreamMemory* memory, bool recompute_all,
                                               std::int64_t now_ms,
                                               std::vector<core::Person>& people) {
  const std::vector<std::size_t> small =
      pose::SmallPeople(detector.config(), bgr.size(), config, people);
  std::vector<std::optional<SecondLook>> last(people.size());
  if (memory != nullptr) last = memory->SecondLooks(people, now_ms);
  SecondLookResult result;
  result.carried.resize(people.size());
  result.found.resize(people.size(), false);
  std::vector<std::optional<SecondLook>> remembered(people.size());
  if (memory != nullptr && !recompute_all &&
      !AnyNeedsLook(small, last, people, memory->config(), posture.min_keypoint_score)) {
    // Skipped: the looks carried, one frame older, each moved with its person.
    const std::vector<core::Person> whole_frame = people;
    for (const std::size_t i : small) {
      people[i] = MovedLook(*last[i], whole_frame[i], posture.min_keypoint_score);
      result.carried[i] = last[i];
      remembered[i] = last[i];
      ++remembered[i]->frames_since;
    }
    Remember(memory, whole_frame, std::move(remembered), now_ms);
    return result;
  }
  const std::vector<core::Person> whole_frame = people;
  if (!small.empty()) {
    PMF_ASSIGN_OR_RETURN(const std::vector<bool> found,
                         pose::LookAgainAt(detector, bgr, config, small, people));
    for (std::size_t j = 0; j < small.size(); ++j) result.found[small[j]] = found[j];
  }
  for (const std::size_t i : small) {
    remembered[i] = SecondLook{whole_frame[i], people[i],
                               geometry::ClassifyPosture(people[i], bgr.rows, posture), now_ms,
                               /*frames_since=*/0};
  }
  Remember(memory, whole_frame, std::move(remembered), now_ms);
  return result;
}

}  // namespace pmf::pipeline
