// What following one person needs besides the models: the appearance model
// and identifier (modules/identify), stereo and person depth and the
// controller (modules/follow), and the turn a target model is built from.
#pragma once

#include "pmf/core/status.h"
#include "pmf/follow/follow_controller.h"
#include "pmf/follow/person_depth.h"
#include "pmf/follow/stereo_depth.h"
#include "pmf/identify/appearance_model.h"
#include "pmf/identify/identifier.h"

namespace pmf::following {

struct FollowingConfig {
  identify::AppearanceModelConfig model;
  identify::IdentifierConfig identifier;
  follow::StereoDepthConfig stereo;
  follow::PersonDepthConfig person_depth;
  follow::FollowConfig follow;
  int max_turn_frames = 720;  // frames a CreateTargetModel stream may send (2 min at 6 fps)
  core::Status Validate() const;
};

}  // namespace pmf::following
