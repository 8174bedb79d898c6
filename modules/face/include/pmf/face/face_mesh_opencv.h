// The face mesh's ONNX file (scripts/convert_facemesh.py --out) run by OpenCV
// 4.6 dnn: the reference the XNNPACK runs of face_mesh.h are checked against
// (tests/face/face_mesh_xnnpack_test.cc) and their peer in pmf-bench. The
// server does not use it: same crop, same mapping back, about twice the time
// (pmf-bench --head-orientation-only).
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <opencv2/dnn.hpp>

#include "pmf/core/status.h"
#include "pmf/face/face_mesh.h"

namespace pmf::face {

class OpenCvFaceMesh {
 public:
  // `onnx_path` empty: core::ModelsDir()/facemesh.onnx. A missing or
  // unloadable model is FAILED_PRECONDITION naming scripts/setup.
  static core::StatusOr<std::unique_ptr<OpenCvFaceMesh>> Create(const std::string& onnx_path = "");

  // As FaceMesh::Run.
  core::StatusOr<FaceMeshResult> Run(const cv::Mat& bgr, const FaceCrop& crop);

 private:
  explicit OpenCvFaceMesh(cv::dnn::Net net) : net_(std::move(net)) {}

  std::mutex mutex_;
  cv::dnn::Net net_;
};

}  // namespace pmf::face
