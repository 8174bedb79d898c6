// What a camera stream's previous frame said about its people, so the next
// frame carries a result that is still valid instead of computing it again.
// The face identity: embedding a face costs ~4-5 ms (alignment, ResNet,
// gallery match), the other per-person stages together ~0.5 ms, and a
// person's identity does not change between frames. A face is embedded again
// when the person is new, had no settled answer, or the answer is due for its
// re-check; "unknown" is settled only for a face too small to be learned or
// matched well. The second look at a small person (pose/small_people.h, a
// network pass): what the last one said and when (SecondLook). And the face
// mesh's crop (social/head_orientation.h): a person the previous frame's mesh
// answered for starts from the crop its landmarks gave, one mesh pass
// instead of up to two.
//
// A person of this frame is the same as one of the previous frame when their
// boxes are each other's best overlap, that overlap is at least min_overlap
// and clearly above any other box's on either side (two people crossing get
// fresh looks). No tracker is needed: the pose stage runs on every
// frame, so consecutive boxes of a person overlap heavily at camera rates.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/face/face_mesh.h"
#include "pmf/geometry/posture.h"
#include "pmf/pipeline/face_stage.h"

namespace pmf::pipeline {

struct ReuseConfig {
  // [ms] of stream time a face identity is carried after it was computed;
  // then the face is embedded again (a wrong match does not live longer).
  std::int64_t face_recheck_ms = 1000;
  // [ms] of stream time an "unknown" face result is carried, when the face
  // was too small for the quality gate (and stays so: FaceStage looks again
  // as soon as the box has grown to where the eyes would pass). Such a face
  // is neither learned nor matched reliably (eyes under 24 px drift 0.15-0.47
  // from the full-size embedding, face_quality.h), so looking again every
  // frame bought nothing but 4-5 ms a face; the same second as a known
  // identity, so a face the gallery learned meanwhile (LearnFace) is met
  // within it. 0 = look at unknown faces on every frame (the old way).
  std::int64_t unknown_face_recheck_ms = 1000;
  // The second look at a small person is skipped while their track keeps
  // the last one's answer: it runs again after this many frames (at 30 fps
  // 5 = 167 ms, at Pepper's 10 fps 0.5 s; a person sits down in about a
  // second), for a new person, or when their whole-frame keypoints moved
  // (second_look_max_keypoint_change). 0 = a second look on every frame.
  int second_look_every_frames = 5;
  // Mean displacement of the whole-frame keypoints (confident on both
  // frames) since the last second look, in box heights and with the box's
  // own shift taken out, above which the person is looked at again.
  double second_look_max_keypoint_change = 0.1;
  // The far-people tiles (pose/far_people.h, two network passes, ~12 of a
  // vtest frame's ~35 ms) run on every this many frames of a stream; on the
  // frames between, the people the last tile pass found beyond the whole
  // frame are carried where they were (a walker 6-9 m away moves ~2 px a
  // frame at 30 fps) unless the whole-frame pass now finds them, and the
  // second look, when it runs, finds them afresh around that box. So a
  // person this far away appears at most this many frames - 1 late. 2 = half
  // the frames (at 30 fps 33 ms late at most). 0 or 1 = tiles on every frame.
  int far_people_every_frames = 2;
  // Only a clear match is carried: at most this L2 distance to its identity
  // (learned on the spot: 0), the gallery's max_learn_distance. A borderline
  // one (here 0.45-0.5, the match threshold 0.5) is looked at again every
  // frame, as without reuse: on a pan across face-api sample2 a woman
  // entering at the frame's edge matched a neighbour at 0.55 (under the
  // former 0.6 threshold), and carrying that for a second put the fast and
  // full modes' identities apart on 9 of 140 faces (tests/server/
  // speed_integration_test.cc). Same-person pairs of dlib's johns: median
  // 0.32.
  float max_carried_distance = 0.45f;
  // Intersection over union of a person's boxes on consecutive frames for
  // them to count as the same person. A walker at 10 fps keeps ~0.8.
  double min_overlap = 0.5;
  // The best overlap must be at least this many times the next best, on
  // either side, or the match is ambiguous and nothing is carried. (Group
  // photos: neighbours sitting shoulder to shoulder overlap by 0.2-0.3.)
  double min_overlap_ratio = 2.0;
  // [ms] of stream time between frames beyond which nothing is carried (a
  // stream that paused may show other people in the same places).
  std::int64_t max_frame_gap_ms = 1000;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("face_recheck_ms", face_recheck_ms);
    f("min_overlap", min_overlap);
    f("min_overlap_ratio", min_overlap_ratio);
    f("max_frame_gap_ms", max_frame_gap_ms);
    f("max_carried_distance", max_carried_distance);
    f("unknown_face_recheck_ms", unknown_face_recheck_ms);
    f("second_look_every_frames", second_look_every_frames);
    f("second_look_max_keypoint_change", second_look_max_keypoint_change);
    f("far_people_every_frames", far_people_every_frames);
  }
  core::Status Validate() const;
};

// A result carried from an earlier frame and how old it is.
template <typename T>
struct Carried {
  T value;
  std::int64_t computed_ms = 0;  // [ms] stream time of the frame that computed it
};

// What the last second look at a small person gave (pose::LookAgainAt).
struct SecondLook {
  core::Person whole_frame;         // the whole-frame pass's person on the frame looked at
  core::Person looked;              // what the look made of them (= whole_frame: found nothing)
  geometry::PostureResult posture;  // from the look's keypoints
  std::int64_t looked_ms = 0;       // [ms] stream time of that frame
  int frames_since = 0;             // frames since it, 0 on its own frame
};

// What the last far-people tile pass of a stream added to its frame.
struct FarPeopleSeen {
  std::vector<core::Person> people;  // as the tiles found them, frame coordinates
  std::int64_t found_ms = 0;         // [ms] stream time of the tiles' frame
  int frames_since = 0;              // frames since it, 0 on its own frame
};

class StreamMemory {
 public:
  explicit StreamMemory(ReuseConfig config = {}) : config_(config) {}

  // Per person of this frame (`now_ms`, stream time), the face result to
  // carry, or nullopt to compute it. Thread-safe.
  std::vector<std::optional<Carried<FaceResult>>> FacesToCarry(
      const std::vector<core::Person>& people, std::int64_t now_ms) const;

  // Per person of this frame, the identity their continuing person of the
  // previous frame had (empty: none, or the stream paused): what the gallery
  // may expect of a fresh look (face_gallery::Sighting::expected_id). Thread-safe.
  std::vector<std::string> PreviousIdentities(const std::vector<core::Person>& people,
                                              std::int64_t now_ms) const;

  // This frame's people and their face results (fresh or carried, with the
  // time each was computed), for the next frame. Thread-safe.
  struct Seen {
    core::Box box;
    std::optional<Carried<FaceResult>> face;
  };
  void Remember(std::vector<Seen> people, std::int64_t now_ms);

  // Per person of this frame, the face mesh crop their continuing person of
  // the previous social frame left (social::StreamLook::next_crop), or
  // nullopt. Kept apart from the faces: a frame without the face stage does
  // not forget them, nor one without the social stage the crops. Thread-safe.
  std::vector<std::optional<face::FaceCrop>> MeshCropsToCarry(
      const std::vector<core::Person>& people, std::int64_t now_ms) const;
  struct MeshSeen {
    core::Box box;
    std::optional<face::FaceCrop> next_crop;
  };
  void RememberMeshCrops(std::vector<MeshSeen> people, std::int64_t now_ms);

  // Per person of this frame (their whole-frame pass), the last second look
  // at their continuing person of the previous frame, or nullopt. Whether it
  // still holds is the caller's (pipeline/second_look.h). Thread-safe.
  std::vector<std::optional<SecondLook>> SecondLooks(const std::vector<core::Person>& people,
                                                     std::int64_t now_ms) const;
  struct LookSeen {
    core::Box box;  // the whole-frame pass's
    std::optional<SecondLook> look;
  };
  void RememberSecondLooks(std::vector<LookSeen> people, std::int64_t now_ms);

  // The people the last far-people tile pass found beyond its frame's
  // whole-frame pass, when they are to be carried onto this frame (`now_ms`)
  // instead of running the tiles: fewer than far_people_every_frames frames
  // since that pass and at most max_frame_gap_ms since the last frame.
  // nullopt: run the tiles. Thread-safe.
  std::optional<FarPeopleSeen> FarPeopleToCarry(std::int64_t now_ms) const;
  // This frame's: `seen.frames_since` 0 for a frame whose tiles ran, one
  // more than the carried one's otherwise. Thread-safe.
  void RememberFarPeople(FarPeopleSeen seen, std::int64_t now_ms);

  const ReuseConfig& config() const { return config_; }

 private:
  const ReuseConfig config_;
  mutable std::mutex mutex_;
  // What the newest frame that said it left, and that frame's stream time
  // (unset: nothing yet). A frame older than it, arriving late (two unary
  // calls racing on one stream), does not replace it.
  template <typename T>
  struct Newest {
    T value{};
    std::optional<std::int64_t> ms;
    void Offer(T offered, std::int64_t now_ms) {
      if (ms && now_ms < *ms) return;
      value = std::move(offered);
      ms = now_ms;
    }
  };
  // Each kind apart: a frame without the face stage does not forget the
  // faces, nor one without the social stage the mesh crops.
  Newest<std::vector<Seen>> faces_;
  Newest<std::vector<MeshSeen>> mesh_crops_;
  Newest<std::vector<LookSeen>> looks_;
  Newest<FarPeopleSeen> far_people_;
};

}  // namespace pmf::pipeline
