// A person's attention from where the head points: the face mesh on a crop
// cut from the pose stage's head keypoints (no face detector needed), run
// again on a crop re-centred and re-sized from its own landmarks (as
// MediaPipe does) when that crop lies clearly elsewhere, its 468 points turned onto a canonical
// face (head_pose.h), attending within AttentionConfig::tolerance_deg of the line to the camera. A
// face whose eyes are closer than `mesh_min_eye_distance_px`, or that the mesh does not take for a
// face, gets the keypoint cues (attention.h) instead.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/face/face_mesh.h"
#include "pmf/social/attention.h"
#include "pmf/social/head_pose.h"

namespace pmf::social {

// The mesh's crop for a person whose both eyes are seen: centred half an eye
// distance below the mid-eye point (the face's middle), `crop_eye_distances`
// eye distances on a side (the eyes' distance, or the ears' / 2.25 when a
// turn foreshortens the eyes), turned with the eye line. nullopt without both
// eyes.
std::optional<face::FaceCrop> MeshCropFromHead(const core::Person& person,
                                               const AttentionConfig& config);

// The second pass's crop, from the first pass's landmarks as MediaPipe makes
// it from a previous frame's mesh: turned so the outer eye corners (33, 263)
// are level, centred on the landmarks' box in that turned frame, its side
// kMeshRecropScale times the box's longer side. nullopt for a degenerate
// mesh (no extent, non-finite points).
std::optional<face::FaceCrop> MeshCropFromLandmarks(const face::FaceMeshResult& mesh);

// MediaPipe's face landmark graph re-crops a face from its landmarks' box
// enlarged 1.5x (its "landmarks to ROI" step); half A of the orientation set
// came out the same for 1.3 to 1.7 (docs/social.md).
inline constexpr double kMeshRecropScale = 1.5;

// How far `second`'s edges lie from `first`'s, in `first`'s sides: the
// centres' distance plus half a side times the turn between them [rad] (a
// turn about the centre moves the middles of the edges by that much). The
// sides' difference is left out: the keypoint crop comes out smaller than
// the landmarks' on nearly every face (median 9 % on half A of the
// orientation set), so it says nothing about a particular face.
double MeshCropMove(const face::FaceCrop& first, const face::FaceCrop& second);

// [MeshCropMove] how far a crop carried from a person's previous frame may
// lie from this frame's keypoint crop and still be used: on one frame the
// landmarks' crops lie up to 0.155 from the keypoint crops (half A of the
// orientation set); further than this, the head has moved since and its crop
// is cut afresh.
inline constexpr double kMaxCarriedCropMove = 0.25;

// A face on a stream: its attention, and the crop its next frame's mesh
// starts from (MeshCropFromLandmarks of the mesh used; nullopt without one).
struct StreamLook {
  std::optional<Attention> attention;
  std::optional<face::FaceCrop> next_crop;
};

class HeadOrientation {
 public:
  // `mesh` null: the keypoint cues for everyone.
  explicit HeadOrientation(std::unique_ptr<face::FaceMesh> mesh) : mesh_(std::move(mesh)) {}

  bool HasMesh() const { return mesh_ != nullptr; }

  // The mesh the angles are solved from: up to `config.mesh_passes` runs of
  // the network, the first on MeshCropFromHead, the second on
  // MeshCropFromLandmarks of the first when that crop moves more than
  // `config.mesh_recrop_min_move` (the first is kept when it does not, or when the
  // second's face flag is below `mesh_min_face_flag`). nullopt when the keypoint cues answer
  // instead (no mesh, no crop, eyes closer than the size rule, a first
  // pass's face flag below `mesh_min_face_flag`). Thread-safe.
  core::StatusOr<std::optional<face::FaceMeshResult>> Mesh(const cv::Mat& bgr,
                                                           const core::Person& person,
                                                           const AttentionConfig& config) const;

  // Mesh() on a stream, as MediaPipe tracks a face: with `carried` (the
  // person's previous frame's StreamLook::next_crop) within
  // kMaxCarriedCropMove of this frame's keypoint crop, one pass on it; else,
  // or when that pass's face flag is below `mesh_min_face_flag`, Mesh().
  // Thread-safe.
  core::StatusOr<std::optional<face::FaceMeshResult>> MeshOnStream(
      const cv::Mat& bgr, const core::Person& person, const AttentionConfig& config,
      const std::optional<face::FaceCrop>& carried) const;

  // Thread-safe. nullopt as EstimateAttention: no head keypoint seen. An
  // error only from the mesh network itself.
  core::StatusOr<std::optional<Attention>> Estimate(const cv::Mat& bgr, const core::Person& person,
                                                    const Pinhole& camera,
                                                    const AttentionConfig& config) const;
  // Estimate() with MeshOnStream(`carried`), and the crop for the next frame.
  core::StatusOr<StreamLook> EstimateOnStream(const cv::Mat& bgr, const core::Person& person,
                                              const Pinhole& camera, const AttentionConfig& config,
                                              const std::optional<face::FaceCrop>& carried) const;

  // Runs of the face mesh network so far, all callers together (what the
  // bench divides by the faces it timed).
  std::int64_t MeshRuns() const { return mesh_runs_.load(std::memory_order_relaxed); }

 private:
  // The first pass's crop: MeshCropFromHead, when the eyes are at least
  // `mesh_min_eye_distance_px` apart.
  static std::optional<face::FaceCrop> FirstCrop(const core::Person& person,
                                                 const AttentionConfig& config);
  core::StatusOr<face::FaceMeshResult> RunMesh(const cv::Mat& bgr,
                                               const face::FaceCrop& crop) const;

  std::unique_ptr<face::FaceMesh> mesh_;
  mutable std::atomic<std::int64_t> mesh_runs_{0};
};

}  // namespace pmf::social
