#include "pmf/face/face_mesh.h"

#include <cmath>
#include <string_view>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "pmf/core/paths.h"
#include "pmf/face/face_detector.h"

namespace pmf::face {
namespace {

// The graph was trained on RGB scaled to [0, 1] (scripts/convert_facemesh.py).
constexpr float kInputScale = 1.0f / 255.0f;
constexpr std::uint32_t kMeshChannels = 3 * kFaceMeshPoints;
constexpr std::string_view kMeshOutput = "mesh";
constexpr std::string_view kFlagOutput = "face_flag";
// [px] bound on a crop's centre and side: cv::warpAffine keeps source
// coordinates in 32-bit fixed point with 10 fractional bits, so beyond ~2^21
// px they wrap and sample the image where the crop is not (measured: a crop
// at 1e30 px read image pixels). No camera frame comes near it.
constexpr float kMaxCropPx = 1 << 20;

// Image -> crop: rotate by -angle about the centre, scale side -> 192.
cv::Matx23d ImageToCrop(const FaceCrop& crop) {
  const double scale = kFaceMeshInputSide / static_cast<double>(crop.side);
  const double degrees = crop.angle_rad * 180.0 / CV_PI;
  cv::Mat affine = cv::getRotationMatrix2D(crop.centre, degrees, scale);
  affine.at<double>(0, 2) += kFaceMeshInputSide * 0.5 - crop.centre.x;
  affine.at<double>(1, 2) += kFaceMeshInputSide * 0.5 - crop.centre.y;
  return cv::Matx23d(affine);
}

// Index of the output called `name` with `channels` channels.
core::StatusOr<std::size_t> FindOutput(const nn::FlatModel& model, std::string_view name,
                                       std::uint32_t channels, const std::string& path) {
  for (std::size_t k = 0; k < model.outputs.size(); ++k) {
    if (model.outputs[k].name == name && model.outputs[k].channels == channels) return k;
  }
  return absl::FailedPreconditionError(absl::StrCat("face mesh model ", path, " has no output ",
                                                    std::string(name), " of ", channels,
                                                    " values; run scripts/setup to convert it"));
}

// BGR bytes -> RGB / 255 floats, NHWC, in one pass.
void FillInput(const cv::Mat& patch_bgr, float* out) {
  for (int y = 0; y < patch_bgr.rows; ++y) {
    const uchar* pixel = patch_bgr.ptr<uchar>(y);
    for (int x = 0; x < patch_bgr.cols; ++x, pixel += 3, out += 3) {
      out[0] = pixel[2] * kInputScale;
      out[1] = pixel[1] * kInputScale;
      out[2] = pixel[0] * kInputScale;
    }
  }
}

}  // namespace

core::StatusOr<cv::Mat> CutFaceMeshInput(const cv::Mat& bgr, const FaceCrop& crop) {
  PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "face mesh"));
  if (!(crop.side > 1.0f) || !std::isfinite(crop.side) || !std::isfinite(crop.angle_rad) ||
      !std::isfinite(crop.centre.x) || !std::isfinite(crop.centre.y)) {
    return absl::InvalidArgumentError("face mesh crop needs a finite side > 1 px");
  }
  if (crop.side > kMaxCropPx || std::abs(crop.centre.x) > kMaxCropPx ||
      std::abs(crop.centre.y) > kMaxCropPx) {
    return absl::InvalidArgumentError("face mesh crop is out of range (beyond 2^20 px)");
  }
  cv::Mat patch;
  try {
    cv::warpAffine(bgr, patch, cv::Mat(ImageToCrop(crop)), {kFaceMeshInputSide, kFaceMeshInputSide},
                   cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  } catch (const cv::Exception& e) {  // allocation; a crop OpenCV cannot map
    return absl::InternalError(std::string("face mesh crop could not be cut: ") + e.what());
  }
  return patch;
}

FaceMeshResult FaceMeshToImage(const float* mesh, float face_flag, const FaceCrop& crop) {
  cv::Matx23d to_image;
  cv::invertAffineTransform(ImageToCrop(crop), to_image);
  const double scale = crop.side / static_cast<double>(kFaceMeshInputSide);  // crop px -> image px
  FaceMeshResult result;
  result.face_flag = face_flag;
  const cv::Matx23d& m = to_image;
  for (int i = 0; i < kFaceMeshPoints; ++i) {
    const double x = mesh[3 * i], y = mesh[3 * i + 1];
    result.points[i] = cv::Point3f(static_cast<float>(m(0, 0) * x + m(0, 1) * y + m(0, 2)),
                                   static_cast<float>(m(1, 0) * x + m(1, 1) * y + m(1, 2)),
                                   static_cast<float>(mesh[3 * i + 2] * scale));
  }
  return result;
}

core::StatusOr<std::unique_ptr<FaceMesh>> FaceMesh::Create(const std::string& flat_path) {
  const std::string path =
      flat_path.empty() ? (core::ModelsDir() / "facemesh.xnn").string() : flat_path;
  PMF_ASSIGN_OR_RETURN(nn::FlatModel model, nn::LoadFlatModel(path));
  if (model.input_channels != 3) {
    return absl::FailedPreconditionError(
        absl::StrCat("face mesh model ", path, " takes ", model.input_channels,
                     " channels, not RGB; run scripts/setup to convert it again"));
  }
  PMF_ASSIGN_OR_RETURN(const std::size_t mesh, FindOutput(model, kMeshOutput, kMeshChannels, path));
  PMF_ASSIGN_OR_RETURN(const std::size_t flag, FindOutput(model, kFlagOutput, 1, path));
  // The calling thread alone, no pool: on the AVX-512 EPYC (2 cores) the
  // network takes 0.92 ms there. With builds sharing the machine (load ~3) a
  // pool of its 2 threads took 1.28 ms median, 5.4 ms p90, and each of
  // PoolOrCaller's probes of the pool ~0.55 s (the parked worker waits for a
  // core before each of the 98 layers), with XNN_FLAG_YIELD_WORKERS or
  // without; and the pool's runtime would hold a second 2.4 MB of packed
  // weights (docs/social.md, Head orientation, Cost).
  PMF_ASSIGN_OR_RETURN(
      std::unique_ptr<nn::XnnpackGraph> graph,
      nn::XnnpackGraph::Create(std::make_shared<const nn::FlatModel>(std::move(model)),
                               kFaceMeshInputSide, kFaceMeshInputSide, /*threadpool=*/nullptr));
  for (const std::size_t k : {mesh, flag}) {
    const nn::FlatShape& shape = graph->output_shape(k);
    if (shape.height != 1 || shape.width != 1) {
      return absl::FailedPreconditionError(
          absl::StrCat("face mesh model ", path, " gives a ", shape.height, "x", shape.width,
                       " output, not one vector; run scripts/setup to convert it again"));
    }
  }
  // Warm-up on the (zero) input: the runtime's first run pays page faults
  // (~1 ms at start-up); keep that out of requests.
  PMF_RETURN_IF_ERROR(graph->InvokeOnCaller());
  return std::unique_ptr<FaceMesh>(new FaceMesh(std::move(graph), mesh, flag));
}

core::StatusOr<FaceMeshResult> FaceMesh::Run(const cv::Mat& bgr, const FaceCrop& crop) {
  PMF_ASSIGN_OR_RETURN(const cv::Mat patch, CutFaceMeshInput(bgr, crop));
  std::lock_guard lock(mutex_);
  FillInput(patch, graph_->input());
  PMF_RETURN_IF_ERROR(graph_->InvokeOnCaller());
  return FaceMeshToImage(graph_->output(mesh_output_), *graph_->output(flag_output_), crop);
}

}  // namespace pmf::face
