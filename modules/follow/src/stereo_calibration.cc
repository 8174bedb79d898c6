#include "pmf/follow/stereo_calibration.h"

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo_images.h"

namespace pmf::follow {
namespace {

using internal::CheckCalibratedSize;
using internal::CheckImage;
using internal::CheckPair;
using internal::SizeText;
using internal::ToGray;

// Zhang's plane-based calibration (behind calibrateCamera) needs at least 3
// views of the board for a unique pinhole solution; OpenCV advises 10 or
// more for a good one.
constexpr int kMinBoardPairs = 3;

// Sub-pixel corner refinement: an 11x11 search window and 30 iterations or
// 0.01 px, OpenCV's calibration samples' values.
constexpr int kCornerWindowHalf = 5;
const cv::TermCriteria kCornerCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
// stereoCalibrate's optimiser: more iterations than its default 30 and a
// tighter step, cheap at a dozen boards.
const cv::TermCriteria kStereoCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6);

// Rotation checks: |R' R - I| and |det R - 1| below this. Values read back
// from a YAML file carry ~1e-16 error; a hand-edited file may carry 1e-9.
constexpr double kRotationTolerance = 1e-6;

std::string ShapeText(const cv::Mat& m) {
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

core::Status CheckFiniteMatrix(const cv::Mat& m, int rows, int cols, std::string_view name) {
  if (m.rows != rows || m.cols != cols || m.channels() != 1) {
    return absl::InvalidArgumentError(std::string(name) + " must be a " + std::to_string(rows) +
                                      "x" + std::to_string(cols) + " matrix, got " +
                                      (m.empty() ? std::string("an empty one") : ShapeText(m)));
  }
  if (!cv::checkRange(m)) {
    return absl::InvalidArgumentError(std::string(name) + " has non-finite values");
  }
  return absl::OkStatus();
}

core::Status CheckCameraMatrix(const cv::Mat& m, cv::Size image_size, std::string_view name) {
  PMF_RETURN_IF_ERROR(CheckFiniteMatrix(m, 3, 3, name));
  cv::Mat m64;
  m.convertTo(m64, CV_64F);
  const cv::Matx33d k = m64;
  if (!(k(0, 0) > 0.0 && k(1, 1) > 0.0)) {
    return absl::InvalidArgumentError(std::string(name) + " needs positive fx and fy [px]");
  }
  if (k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    return absl::InvalidArgumentError(std::string(name) + " must be [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (k(0, 2) < 0.0 || k(0, 2) > image_size.width || k(1, 2) < 0.0 || k(1, 2) > image_size.height) {
    return absl::InvalidArgumentError(std::string(name) + ": principal point outside the " +
                                      SizeText(image_size) + " image");
  }
  return absl::OkStatus();
}

core::Status CheckDistortion(const cv::Mat& d, std::string_view name) {
  const int n = static_cast<int>(d.total());
  const bool vector_shape = d.rows == 1 || d.cols == 1;
  if (!vector_shape || d.channels() != 1 || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    return absl::InvalidArgumentError(std::string(name) +
                                      " must be 1xN with N = 4, 5, 8, 12 or 14 (OpenCV order "
                                      "k1 k2 p1 p2 k3 ...), got " +
                                      (d.empty() ? std::string("an empty matrix") : ShapeText(d)));
  }
  if (!cv::checkRange(d)) {
    return absl::InvalidArgumentError(std::string(name) + " has non-finite values");
  }
  return absl::OkStatus();
}

core::Status CheckRotation(const cv::Mat& r) {
  PMF_RETURN_IF_ERROR(CheckFiniteMatrix(r, 3, 3, "rotation"));
  cv::Mat r64;
  r.convertTo(r64, CV_64F);
  const double orthogonality = cv::norm(r64.t() * r64, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF);
  if (orthogonality > kRotationTolerance ||
      std::abs(cv::determinant(r64) - 1.0) > kRotationTolerance) {
    return absl::InvalidArgumentError(
        "rotation must be a proper rotation matrix (orthonormal, determinant +1)");
  }
  return absl::OkStatus();
}

core::Status CheckTranslation(const cv::Mat& t) {
  if (t.total() != 3 || (t.rows != 1 && t.cols != 1) || t.channels() != 1) {
    return absl::InvalidArgumentError("translation must be a 3x1 vector [m], got " +
                                      (t.empty() ? std::string("an empty matrix") : ShapeText(t)));
  }
  if (!cv::checkRange(t)) return absl::InvalidArgumentError("translation has non-finite values");
  if (!(cv::norm(t) > 0.0)) return absl::InvalidArgumentError("translation is zero: no baseline");
  return absl::OkStatus();
}

core::Status KeyError(const std::filesystem::path& path, std::string_view key,
                      std::string_view what) {
  return absl::InvalidArgumentError("stereo calibration " + path.string() + ": key '" +
                                    std::string(key) + "' " + std::string(what));
}

core::StatusOr<int> ReadInt(const cv::FileStorage& fs, const std::filesystem::path& path,
                            const char* key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return KeyError(path, key, "is missing");
  if (!node.isInt()) return KeyError(path, key, "must be an integer");
  return static_cast<int>(node);
}

// A matrix, converted to CV_64F.
core::StatusOr<cv::Mat> ReadMatrix(const cv::FileStorage& fs, const std::filesystem::path& path,
                                   const char* key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return KeyError(path, key, "is missing");
  if (!node.isMap() || node["data"].empty()) {
    return KeyError(path, key, "must be an !!opencv-matrix (rows, cols, dt, data)");
  }
  cv::Mat m;
  node >> m;
  if (m.empty()) return KeyError(path, key, "is an empty matrix");
  cv::Mat m64;
  m.convertTo(m64, CV_64F);
  return m64;
}

core::StatusOr<StereoCalibration> ReadCalibration(const cv::FileStorage& fs,
                                                  const std::filesystem::path& path) {
  StereoCalibration c;
  PMF_ASSIGN_OR_RETURN(c.image_size.width, ReadInt(fs, path, "image_width"));
  PMF_ASSIGN_OR_RETURN(c.image_size.height, ReadInt(fs, path, "image_height"));
  PMF_ASSIGN_OR_RETURN(c.camera_matrix_left, ReadMatrix(fs, path, "camera_matrix_left"));
  PMF_ASSIGN_OR_RETURN(c.distortion_left, ReadMatrix(fs, path, "distortion_left"));
  PMF_ASSIGN_OR_RETURN(c.camera_matrix_right, ReadMatrix(fs, path, "camera_matrix_right"));
  PMF_ASSIGN_OR_RETURN(c.distortion_right, ReadMatrix(fs, path, "distortion_right"));
  PMF_ASSIGN_OR_RETURN(c.rotation, ReadMatrix(fs, path, "rotation"));
  PMF_ASSIGN_OR_RETURN(c.translation, ReadMatrix(fs, path, "translation"));
  const cv::FileNode rms = fs["rms_px"];
  if (!rms.empty()) {
    if (!rms.isReal() && !rms.isInt()) return KeyError(path, "rms_px", "must be a number");
    c.rms_px = static_cast<double>(rms);
  }
  return c;
}

struct BoardViews {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
};

std::vector<cv::Point3f> BoardCorners(cv::Size inner_corners, double square_m) {
  std::vector<cv::Point3f> corners;
  for (int row = 0; row < inner_corners.height; ++row) {
    for (int col = 0; col < inner_corners.width; ++col) {
      corners.emplace_back(static_cast<float>(col * square_m), static_cast<float>(row * square_m),
                           0.0f);
    }
  }
  return corners;
}

// The board's inner corners to sub-pixel accuracy, or nothing when the whole
// board is not found.
std::optional<std::vector<cv::Point2f>> FindBoard(const cv::Mat& gray, cv::Size inner_corners) {
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (!cv::findChessboardCorners(gray, inner_corners, corners, flags)) return std::nullopt;
  const cv::Size window(kCornerWindowHalf, kCornerWindowHalf);
  cv::cornerSubPix(gray, corners, window, cv::Size(-1, -1), kCornerCriteria);
  return corners;
}

core::Status CheckCalibrationInput(const std::vector<cv::Mat>& left,
                                   const std::vector<cv::Mat>& right, cv::Size inner_corners,
                                   double square_m) {
  if (left.size() != right.size()) {
    return absl::InvalidArgumentError("calibration needs as many left images as right ones, got " +
                                      std::to_string(left.size()) + " and " +
                                      std::to_string(right.size()));
  }
  if (left.empty()) return absl::InvalidArgumentError("calibration needs chessboard image pairs");
  if (inner_corners.width < 2 || inner_corners.height < 2) {
    return absl::InvalidArgumentError("board needs at least 2x2 inner corners, got " +
                                      SizeText(inner_corners));
  }
  if (!(square_m > 0.0) || !std::isfinite(square_m)) {
    return absl::InvalidArgumentError("square size must be positive [m]");
  }
  for (std::size_t i = 0; i < left.size(); ++i) {
    core::Status pair = CheckPair(left[i], right[i]);
    if (pair.ok()) pair = CheckCalibratedSize(left[i], left[0].size());
    if (!pair.ok()) {
      return absl::InvalidArgumentError("calibration pair " + std::to_string(i) + ": " +
                                        std::string(pair.message()));
    }
  }
  return absl::OkStatus();
}

core::StatusOr<BoardViews> FindBoards(const std::vector<cv::Mat>& left,
                                      const std::vector<cv::Mat>& right, cv::Size inner_corners,
                                      double square_m) {
  BoardViews views;
  const std::vector<cv::Point3f> board = BoardCorners(inner_corners, square_m);
  for (std::size_t i = 0; i < left.size(); ++i) {
    auto left_corners = FindBoard(ToGray(left[i]), inner_corners);
    if (!left_corners) continue;
    auto right_corners = FindBoard(ToGray(right[i]), inner_corners);
    if (!right_corners) continue;
    views.object.push_back(board);
    views.left.push_back(std::move(*left_corners));
    views.right.push_back(std::move(*right_corners));
  }
  if (static_cast<int>(views.object.size()) < kMinBoardPairs) {
    return absl::InvalidArgumentError(
        "the whole " + SizeText(inner_corners) +
        " inner-corner chessboard was found in both images of " +
        std::to_string(views.object.size()) + " of " + std::to_string(left.size()) +
        " pairs; calibration needs at least " + std::to_string(kMinBoardPairs));
  }
  return views;
}

// Each camera alone first (a good start), then both cameras and their pose
// refined together.
StereoCalibration Calibrate(const BoardViews& views, cv::Size image_size) {
  StereoCalibration c;
  c.image_size = image_size;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::calibrateCamera(views.object, views.left, image_size, c.camera_matrix_left, c.distortion_left,
                      rvecs, tvecs);
  cv::calibrateCamera(views.object, views.right, image_size, c.camera_matrix_right,
                      c.distortion_right, rvecs, tvecs);
  cv::Mat essential, fundamental;
  c.rms_px = cv::stereoCalibrate(views.object, views.left, views.right, c.camera_matrix_left,
                                 c.distortion_left, c.camera_matrix_right, c.distortion_right,
                                 image_size, c.rotation, c.translation, essential, fundamental,
                                 cv::CALIB_USE_INTRINSIC_GUESS, kStereoCriteria);
  return c;
}

}  // namespace

core::Status StereoCalibration::Validate() const {
  if (image_size.width <= 0 || image_size.height <= 0) {
    return absl::InvalidArgumentError("stereo calibration: image size must be positive, got " +
                                      SizeText(image_size));
  }
  core::Status status = CheckCameraMatrix(camera_matrix_left, image_size, "camera_matrix_left");
  if (status.ok()) status = CheckDistortion(distortion_left, "distortion_left");
  if (status.ok())
    status = CheckCameraMatrix(camera_matrix_right, image_size, "camera_matrix_right");
  if (status.ok()) status = CheckDistortion(distortion_right, "distortion_right");
  if (status.ok()) status = CheckRotation(rotation);
  if (status.ok()) status = CheckTranslation(translation);
  if (status.ok() && !(rms_px >= 0.0 && std::isfinite(rms_px))) {
    status = absl::InvalidArgumentError("rms_px must be >= 0");
  }
  if (status.ok()) return status;
  return absl::InvalidArgumentError("stereo calibration: " + std::string(status.message()));
}

core::StatusOr<StereoCalibration> StereoCalibration::Load(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::NotFoundError("stereo calibration file " + path.string() + " not found");
  }
  core::StatusOr<StereoCalibration> calibration;
  try {
    cv::FileStorage fs(path.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      return absl::InvalidArgumentError("cannot open stereo calibration " + path.string());
    }
    calibration = ReadCalibration(fs, path);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError("stereo calibration " + path.string() +
                                      " is not OpenCV FileStorage YAML: " + e.what());
  }
  if (!calibration.ok()) return calibration.status();
  const core::Status valid = calibration->Validate();
  if (!valid.ok()) {
    return absl::InvalidArgumentError(path.string() + ": " + std::string(valid.message()));
  }
  return calibration;
}

core::Status StereoCalibration::Save(const std::filesystem::path& path) const {
  PMF_RETURN_IF_ERROR(Validate());
  // Checked here: FileStorage would also log an error of its own.
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) {
    return absl::FailedPreconditionError("cannot write stereo calibration " + path.string() +
                                         ": directory " + dir.string() + " does not exist");
  }
  try {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      return absl::FailedPreconditionError("cannot write stereo calibration " + path.string());
    }
    fs.writeComment(
        "pmf stereo calibration (modules/follow/include/pmf/follow/stereo_calibration.h). Camera "
        "matrices [px]; X_right = rotation * X_left + translation, translation [m].");
    fs << "image_width" << image_size.width << "image_height" << image_size.height;
    fs << "camera_matrix_left" << camera_matrix_left << "distortion_left"
       << distortion_left.reshape(1, 1);
    fs << "camera_matrix_right" << camera_matrix_right << "distortion_right"
       << distortion_right.reshape(1, 1);
    fs << "rotation" << rotation << "translation" << translation.reshape(1, 3);
    fs << "rms_px" << rms_px;
    fs.release();
  } catch (const cv::Exception& e) {
    return absl::FailedPreconditionError("cannot write stereo calibration " + path.string() + ": " +
                                         e.what());
  }
  return absl::OkStatus();
}

core::StatusOr<StereoCalibration> CalibrateStereo(const std::vector<cv::Mat>& left,
                                                  const std::vector<cv::Mat>& right,
                                                  cv::Size board_inner_corners, double square_m) {
  PMF_RETURN_IF_ERROR(CheckCalibrationInput(left, right, board_inner_corners, square_m));
  try {
    PMF_ASSIGN_OR_RETURN(BoardViews views, FindBoards(left, right, board_inner_corners, square_m));
    StereoCalibration calibration = Calibrate(views, left[0].size());
    PMF_RETURN_IF_ERROR(calibration.Validate());
    return calibration;
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("stereo calibration failed: ") + e.what());
  }
}

}  // namespace pmf::follow
