// What a camera stream's previous frame said about its people, so the next
// frame carries a result that is still valid instead of computing it again.
// Today that is the face identity: embedding a face costs ~4-5 ms (alignment,
// ResNet, gallery match), the other per-person stages together ~0.5 ms, and a
// person's identity does not change between frames. A face is embedded again
// when the person is new, had no identity, or the identity is due for its
// re-check. And the face mesh's crop (social/head_orientation.h): a person
// the previous frame's mesh answered for starts from the crop its landmarks
// gave, one mesh pass instead of up to two.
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
#include <vector>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/face/face_mesh.h"
#include "pmf/pipeline/face_stage.h"

namespace pmf::pipeline {

struct ReuseConfig {
  // [ms] of stream time a face identity is carried after it was computed;
  // then the face is embedded again (a wrong match does not live longer).
  std::int64_t face_recheck_ms = 1000;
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
  }
  core::Status Validate() const;
};

// A result carried from an earlier frame and how old it is.
template <typename T>
struct Carried {
  T value;
  std::int64_t computed_ms = 0;  // [ms] stream time of the frame that computed it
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

  const ReuseConfig& config() const { return config_; }

 private:
  const ReuseConfig config_;
  mutable std::mutex mutex_;
  std::vector<Seen> previous_;
  std::optional<std::int64_t> previous_ms_;
  std::vector<MeshSeen> previous_mesh_;
  std::optional<std::int64_t> previous_mesh_ms_;
};

}  // namespace pmf::pipeline
