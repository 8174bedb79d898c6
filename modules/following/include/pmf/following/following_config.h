// What following one person needs besides the models: the appearance model
// and identifier (modules/target_id), stereo and person depth and the
// controller (modules/follow), and the turn a target model is built from.
#pragma once

#include "pmf/core/status.h"
#include "pmf/follow/follow_controller.h"
#include "pmf/follow/person_depth.h"
#include "pmf/follow/stereo_depth.h"
#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/identifier.h"

namespace pmf::following {

struct FollowingConfig {
  target_id::AppearanceModelConfig model;
  target_id::IdentifierConfig identifier;
  follow::StereoDepthConfig stereo;
  follow::PersonDepthConfig person_depth;
  follow::FollowConfig follow;
  int max_turn_frames = 720;  // frames a CreateTargetModel stream may send (2 min at 6 fps)
  // Candidate boxes one Identify call may bring; more is RESOURCE_EXHAUSTED.
  // Each box is matched against the model's images, so this bounds a call's
  // work; 64 is limits.max_people_per_frame's default, as many people as a
  // frame may hold.
  int max_identify_candidates = 64;
  // [MB] server-wide budget of the turns being built by concurrent
  // CreateTargetModel calls (TurnMemoryBudget; docs/following.md "Memory"),
  // >= 1. 1024: one 1080p frame's SIFT work at a time (~540 MB with the
  // frame, target_id/src/turn_builder.cc) plus what three 200-frame 1080p
  // turns hold (features ~16 MB and up to 60 PNG crops, ~50-120 MB a turn),
  // with room to spare; the hand measurement of issue 20 had one such call
  // at 3.8 GB and three at 10 GB before turns kept features, not frames.
  int max_turn_memory_mb = 1024;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    model.VisitFields(f);
    f("max_turn_frames", max_turn_frames);
    f("max_identify_candidates", max_identify_candidates);
    f("max_turn_memory_mb", max_turn_memory_mb);
    identifier.VisitFields(f);
    follow.VisitFields(f);
    f.Section("person_depth", person_depth);
    f.Section("stereo", stereo);
  }
  core::Status Validate() const;
};

}  // namespace pmf::following
