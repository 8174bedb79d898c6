// Head orientation from the face mesh's own 3-D points (all 468 of them):
// the rotation that best turns a canonical face onto the mesh (orthogonal
// Procrustes / Kabsch), after the mesh is seen along the line of sight, as
// angles relative to that line: yaw = pitch = 0 is a head pointing straight
// at the camera, wherever in the frame it is.
//
// Frames and signs (docs/social.md):
//   camera: x right, y down, z along the optical axis (OpenCV's).
//   line of sight: the camera frame turned so its z axis runs from the camera
//     through the nose tip; yaw, pitch and roll are measured in it.
//   yaw > 0: the head turns to its own left (its face toward the image's
//     right for a person facing the camera); pitch > 0: chin up; roll > 0:
//     the top of the head tilts toward the image's right (the person's left
//     shoulder). off_camera: the angle between the face's forward direction
//     and the line from the head to the camera, yaw and pitch together.
#pragma once

#include <array>
#include <optional>

#include <opencv2/core.hpp>

#include "pmf/face/face_mesh.h"

namespace pmf::social {

struct HeadAngles {
  double yaw_deg = 0.0;         // [deg]
  double pitch_deg = 0.0;       // [deg]
  double roll_deg = 0.0;        // [deg]
  double off_camera_deg = 0.0;  // [deg] in [0, 180]
};

// The face mesh's points as FaceMeshResult gives them: x, y in the image's
// pixels, z the depth in the same pixels (larger = further from the camera).
using MeshPoints = std::array<cv::Point3f, face::kFaceMeshPoints>;

// The pinhole the mesh was seen through (geometry::CameraModel's).
struct Pinhole {
  double focal_px = 0.0;  // [px]
  double centre_x_px = 0.0;
  double centre_y_px = 0.0;
};

// The canonical face the mesh is solved against [mm], in the camera's axes
// for a face looking straight into it (x to the image's right, y down, z away
// from the camera), origin at the nose tip, scaled so the outer eye corners
// are 90 mm apart: the mean of the face mesh's own points over the faces of
// half A of tests/pipeline/labels/head_orientation.txt labelled as pointing
// at the camera, made mirror-symmetric (scripts/fit_canonical_mesh_face.py).
const MeshPoints& CanonicalMeshFace();

// The mesh as a camera turned to look straight at its nose tip would see
// it: each point's ray turned by the line of sight and projected again with
// the same focal length (x, y relative to that camera's centre; z kept).
// A face off the optical axis is seen obliquely by the real image plane,
// stretched along the direction to the image centre; this undoes that.
MeshPoints AlongLineOfSight(const MeshPoints& points, const Pinhole& camera);

// The head's angles from the mesh's points (AlongLineOfSight, then the
// rotation from the canonical face). nullopt without a focal length, with a
// non-finite point, or with points that span no plane.
std::optional<HeadAngles> SolveHeadAngles(const MeshPoints& points, const Pinhole& camera);

}  // namespace pmf::social
