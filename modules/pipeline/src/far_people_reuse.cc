#include "pmf/pipeline/far_people_reuse.h"

#include <utility>

namespace pmf::pipeline {

core::StatusOr<FarPeopleResult> AddFarPeople(pose::MoveNetDetector& detector, const cv::Mat& bgr,
                                             const pose::FarPeopleConfig& config,
                                             StreamMemory* memory, bool recompute_all,
                                             std::int64_t now_ms,
                                             std::vector<core::Person>& people) {
  const std::size_t whole_frame = people.size();
  FarPeopleResult result;
  std::optional<FarPeopleSeen> carried;
  if (memory != nullptr && !recompute_all) carried = memory->FarPeopleToCarry(now_ms);
  if (carried) {
    pose::MergeFarPeople(carried->people, config, people);
    result.carried_from_ms.resize(people.size());
    for (std::size_t i = whole_frame; i < people.size(); ++i) {
      result.carried_from_ms[i] = carried->found_ms;
    }
    ++carried->frames_since;
    memory->RememberFarPeople(std::move(*carried), now_ms);
    return result;
  }
  PMF_RETURN_IF_ERROR(pose::FindFarPeople(detector, bgr, config, people));
  result.carried_from_ms.resize(people.size());
  if (memory != nullptr) {
    FarPeopleSeen seen;
    seen.people.assign(people.begin() + static_cast<std::ptrdiff_t>(whole_frame), people.end());
    seen.found_ms = now_ms;
    memory->RememberFarPeople(std::move(seen), now_ms);
  }
  return result;
}

}  // namespace pmf::pipeline
