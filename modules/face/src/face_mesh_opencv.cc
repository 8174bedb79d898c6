#include "pmf/face/face_mesh_opencv.h"

#include <filesystem>
#include <utility>
#include <vector>

#include "pmf/core/paths.h"

namespace pmf::face {
namespace {

// As face_mesh.cc: RGB scaled to [0, 1].
constexpr double kInputScale = 1.0 / 255.0;
const std::vector<std::string> kOutputNames = {"mesh", "face_flag"};

}  // namespace

core::StatusOr<std::unique_ptr<OpenCvFaceMesh>> OpenCvFaceMesh::Create(
    const std::string& onnx_path) {
  const std::string path =
      onnx_path.empty() ? (core::ModelsDir() / "facemesh.onnx").string() : onnx_path;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::FailedPreconditionError("face mesh model not found at " + path +
                                         "; run scripts/setup to fetch and convert it");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return absl::FailedPreconditionError("cannot load face mesh model " + path + ": " + e.what());
  }
  if (net.empty()) return absl::FailedPreconditionError("face mesh model " + path + " is empty");
  return std::unique_ptr<OpenCvFaceMesh>(new OpenCvFaceMesh(std::move(net)));
}

core::StatusOr<FaceMeshResult> OpenCvFaceMesh::Run(const cv::Mat& bgr, const FaceCrop& crop) {
  PMF_ASSIGN_OR_RETURN(const cv::Mat patch, CutFaceMeshInput(bgr, crop));
  const cv::Mat blob = cv::dnn::blobFromImage(patch, kInputScale, {}, {}, /*swapRB=*/true);
  std::vector<cv::Mat> outputs;
  try {
    std::lock_guard lock(mutex_);
    net_.setInput(blob);
    net_.forward(outputs, kOutputNames);
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("face mesh network failed: ") + e.what());
  }
  if (outputs.size() != 2 || outputs[0].total() != 3 * kFaceMeshPoints || outputs[1].total() != 1 ||
      outputs[0].type() != CV_32F || outputs[1].type() != CV_32F) {
    return absl::InternalError("face mesh network returned unexpected outputs");
  }
  return FaceMeshToImage(outputs[0].ptr<float>(), *outputs[1].ptr<float>(), crop);
}

}  // namespace pmf::face
