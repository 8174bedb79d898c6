#include "pmf/following/following_config.h"

#include "absl/strings/str_cat.h"

namespace pmf::following {

core::Status FollowingConfig::Validate() const {
  PMF_RETURN_IF_ERROR(model.Validate());
  PMF_RETURN_IF_ERROR(identifier.Validate());
  PMF_RETURN_IF_ERROR(stereo.Validate());
  PMF_RETURN_IF_ERROR(person_depth.Validate());
  PMF_RETURN_IF_ERROR(follow.Validate());
  if (max_turn_frames < 1) return absl::InvalidArgumentError("max_turn_frames must be >= 1");
  if (max_identify_candidates < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_identify_candidates must be >= 1, got ", max_identify_candidates));
  }
  if (max_turn_memory_mb < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_turn_memory_mb must be >= 1, got ", max_turn_memory_mb));
  }
  return absl::OkStatus();
}

}  // namespace pmf::following
