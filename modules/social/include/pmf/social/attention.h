// Whether a person faces the robot's camera. Faces big enough for the face
// mesh get head angles (head_orientation.h: attending = the head points at
// the camera within `tolerance_deg`); the rest, and a face the mesh does not
// recognise, get the cues below, from the head keypoints alone (nose, eyes,
// ears: what MoveNet gives every person, at any size).
//
// Two cues, each 1 when the head is turned to the camera and falling to 0:
//   frontal: yaw. The nose's offset from the mid-eye point in half eye
//     distances, |n - m| / (e / 2): 0 facing the camera, ~1 at 45 degrees
//     (the nose over one eye), large in profile. 1 up to `frontal_yaw`,
//     0 from frontal_yaw + yaw_band.
//   level: pitch. The mid-ear row below the mid-eye row in eye distances:
//     the ears sit ~2 cm below the pupils (default_profile.h), so a level
//     head shows them a little lower (+0.2 to +0.5 on the labelled photos);
//     a head bowed to a phone or a table lifts them to the eyes' row and
//     above. 1 from `level_pitch` + pitch_band up, 0 at level_pitch and below.
// score = frontal * level, attending = score >= `min_score`. A head without
// both eyes and the nose seen (a back, a profile) scores 0; without ears the
// level cue is 1 (not known, not held against the person).
// The eyes' own direction is not seen at this resolution: a face turned to
// the camera whose eyes look down at a ball still counts as attending.
// Constants fitted on the "fitted" set of tests/pipeline/labels/attention.txt
// (44 people in 12 real photos, 39 right); on the held-out set 12 of 17 right:
// a face turned to within ~30 degrees whose eyes look elsewhere still counts
// as attending (docs/social.md).
#pragma once

#include <optional>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/geometry/limbs.h"
#include "pmf/social/head_pose.h"

namespace pmf::social {

// How an Attention was obtained.
enum class AttentionSource {
  kKeypoints,  // the keypoint cues above: a face too small for the mesh, or no mesh
  kFaceMesh,   // the head's angles from the face mesh (head_orientation.h)
};

struct Attention {
  double score = 0.0;  // [0, 1]
  bool attending = false;
  AttentionSource source = AttentionSource::kKeypoints;
  std::optional<HeadAngles> head{};  // set with kFaceMesh
  // [deg] the tolerance `attending` was judged with (kFaceMesh), so a
  // stream can add its hysteresis to it (stream/social_events.h).
  double tolerance_deg = 0.0;
};

struct AttentionConfig {
  float min_keypoint_score = geometry::kDefaultMinKeypointScore;
  double frontal_yaw = 0.6;   // [half eye distances] nose offset still fully frontal
  double yaw_band = 1.0;      // [half eye distances] from fully frontal to turned away
  double level_pitch = -0.2;  // [eye distances] ears this far above the eyes: bowed
  double pitch_band = 0.2;    // [eye distances] from bowed to level
  double min_score = 0.5;     // attending from this score on
  // Head orientation from the face mesh (head_orientation.h), for faces
  // whose eyes are at least `mesh_min_eye_distance_px` apart:
  // [deg] attending when the face's forward direction is within this of the
  // line to the camera (NAOqi's LookingAtRobot is head angles within a
  // tolerance too; issue 21 asks for "about 20 degrees").
  double tolerance_deg = 20.0;
  // [px] eye-to-eye distance (keypoints) from which the mesh runs; below it the
  // keypoint cues answer. Chosen on half A of labels/head_orientation.txt.
  double mesh_min_eye_distance_px = 8.0;
  // [eye distances] side of the square crop the mesh sees. MediaPipe crops
  // its detector's face box enlarged 1.5x, about 3.5 eye distances.
  double mesh_crop_eye_distances = 3.5;
  // [0, 1] the mesh's face flag below which its landmarks are not used (a
  // back of the head, a hand over the face): the keypoint cues answer.
  double mesh_min_face_flag = 0.5;
  // Runs of the mesh per face at most: 1 (on the crop from the keypoints) or
  // 2 (then on a crop re-centred from the first run's landmarks, as MediaPipe
  // does, when that crop moves more than `mesh_recrop_min_move`: 1.17
  // runs a face in pmf-bench). Chosen on half A of labels/head_orientation.txt.
  int mesh_passes = 2;
  // [crop sides] the second pass runs only when its crop moves more than
  // this from the first (MeshCropMove, head_orientation.h); 0 = always.
  // Fitted on half A of the orientation set: the two heads the second pass
  // puts right there moved 0.135 and 0.155 (both in 2007_007763.jpg); of the
  // 26 faces the mesh takes, 8 move more than 0.12 (the rest 0.02-0.115 gain
  // nothing from it), so A keeps its 29/31 at 1.31 passes a face instead of 2.
  double mesh_recrop_min_move = 0.12;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("min_keypoint_score", min_keypoint_score);
    f("frontal_yaw", frontal_yaw);
    f("yaw_band", yaw_band);
    f("level_pitch", level_pitch);
    f("pitch_band", pitch_band);
    f("min_score", min_score);
    f("tolerance_deg", tolerance_deg);
    f("mesh_min_eye_distance_px", mesh_min_eye_distance_px);
    f("mesh_crop_eye_distances", mesh_crop_eye_distances);
    f("mesh_min_face_flag", mesh_min_face_flag);
    f("mesh_passes", mesh_passes);
    f("mesh_recrop_min_move", mesh_recrop_min_move);
  }
  core::Status Validate() const;
};

// The keypoint cues. nullopt when the person shows no head keypoint at all
// (nothing to judge).
std::optional<Attention> EstimateAttention(const core::Person& person,
                                           const AttentionConfig& config);

// The attention of a head whose angles are known: attending within
// `tolerance_deg` of the camera; score 1 pointing at it, 0.5 at the
// tolerance, 0 from twice the tolerance (linear in between).
Attention AttentionFromHead(const HeadAngles& head, const AttentionConfig& config);

}  // namespace pmf::social
