// A person's attention from where the head points: the face mesh on a crop
// cut from the pose stage's head keypoints (no face detector needed), its six
// landmarks through the frame's camera (head_pose.h), attending within
// AttentionConfig::tolerance_deg of the line to the camera. A face whose eyes
// are closer than `mesh_min_eye_distance_px`, or that the mesh does not take
// for a face, gets the keypoint cues (attention.h) instead.
#pragma once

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

// The six landmarks head_pose.h solves from, out of the mesh.
FaceLandmarks LandmarksFromMesh(const face::FaceMeshResult& mesh);

class HeadOrientation {
 public:
  // `mesh` null: the keypoint cues for everyone.
  explicit HeadOrientation(std::unique_ptr<face::FaceMesh> mesh) : mesh_(std::move(mesh)) {}

  bool HasMesh() const { return mesh_ != nullptr; }

  // Thread-safe. nullopt as EstimateAttention: no head keypoint seen. An
  // error only from the mesh network itself.
  core::StatusOr<std::optional<Attention>> Estimate(const cv::Mat& bgr, const core::Person& person,
                                                    const Pinhole& camera,
                                                    const AttentionConfig& config) const;

 private:
  std::unique_ptr<face::FaceMesh> mesh_;
};

}  // namespace pmf::social
