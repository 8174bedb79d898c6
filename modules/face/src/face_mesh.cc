#include "pmf/face/face_mesh.h"

#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "pmf/face/face_detector.h"

namespace pmf::face {
namespace {

// The graph was trained on RGB scaled to [0, 1] (scripts/convert_facemesh.py).
constexpr double kInputScale = 1.0 / 255.0;
const std::vector<std::string> kOutputNames = {"mesh", "face_flag"};

// Image -> crop: rotate by -angle about the centre, scale side -> 192.
cv::Mat ImageToCrop(const FaceCrop& crop) {
  const double scale = kFaceMeshInputSide / static_cast<double>(crop.side);
  const double degrees = crop.angle_rad * 180.0 / CV_PI;
  cv::Mat affine = cv::getRotationMatrix2D(crop.centre, degrees, scale);
  affine.at<double>(0, 2) += kFaceMeshInputSide * 0.5 - crop.centre.x;
  affine.at<double>(1, 2) += kFaceMeshInputSide * 0.5 - crop.centre.y;
  return affine;
}

}  // namespace

core::StatusOr<std::unique_ptr<FaceMesh>> FaceMesh::Create(const std::string& onnx_path) {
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
  return std::unique_ptr<FaceMesh>(new FaceMesh(std::move(net)));
}

core::StatusOr<FaceMeshResult> FaceMesh::Run(const cv::Mat& bgr, const FaceCrop& crop) {
  PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "face mesh"));
  if (!(crop.side > 1.0f) || !std::isfinite(crop.side) || !std::isfinite(crop.angle_rad) ||
      !std::isfinite(crop.centre.x) || !std::isfinite(crop.centre.y)) {
    return absl::InvalidArgumentError("face mesh crop needs a finite side > 1 px");
  }
  const cv::Mat to_crop = ImageToCrop(crop);
  cv::Mat patch;
  cv::warpAffine(bgr, patch, to_crop, {kFaceMeshInputSide, kFaceMeshInputSide}, cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT);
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
  cv::Mat to_image;
  cv::invertAffineTransform(to_crop, to_image);
  const double scale = crop.side / static_cast<double>(kFaceMeshInputSide);  // crop px -> image px
  const float* mesh = outputs[0].ptr<float>();
  FaceMeshResult result;
  result.face_flag = *outputs[1].ptr<float>();
  const cv::Matx23d m(to_image);
  for (int i = 0; i < kFaceMeshPoints; ++i) {
    const double x = mesh[3 * i], y = mesh[3 * i + 1];
    result.points[i] = cv::Point3f(static_cast<float>(m(0, 0) * x + m(0, 1) * y + m(0, 2)),
                                   static_cast<float>(m(1, 0) * x + m(1, 1) * y + m(1, 2)),
                                   static_cast<float>(mesh[3 * i + 2] * scale));
  }
  return result;
}

}  // namespace pmf::face
