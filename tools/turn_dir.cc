#include "turn_dir.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

namespace pmf::tools {
namespace fs = std::filesystem;

namespace {

// [mm] per [m]: the depth PNG's unit (DEPTH_FORMAT_UINT16_MM on the wire).
constexpr double kMillimetresPerMetre = 1000.0;
constexpr double kFarthestM = 65.535;  // [m] the largest 16-bit millimetre value

cv::Mat Millimetres(const cv::Mat& depth_m) {
  cv::Mat known = depth_m.clone();
  cv::patchNaNs(known, 0.0);           // NaN: unknown
  known = cv::min(known, kFarthestM);  // +inf and beyond: the farthest value
  cv::Mat mm;
  known.convertTo(mm, CV_16U, kMillimetresPerMetre);  // negative: 0, unknown
  return mm;
}

bool IsImage(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const std::string name = path.filename().string();
  const bool depth = name.size() > 10 && name.ends_with(".depth.png");
  return !depth && (ext == ".png" || ext == ".jpg" || ext == ".jpeg");
}

}  // namespace

core::Status WriteTurnFrame(const fs::path& stem, const cv::Mat& bgr, const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1 || depth_m.size() != bgr.size()) {
    return absl::InvalidArgumentError("depth of " + stem.string() +
                                      " is not a one-channel float image of the frame's size");
  }
  const std::string colour = stem.string() + ".png";
  const std::string depth = stem.string() + ".depth.png";
  if (!cv::imwrite(colour, bgr)) return absl::FailedPreconditionError("cannot write " + colour);
  if (!cv::imwrite(depth, Millimetres(depth_m))) {
    return absl::FailedPreconditionError("cannot write " + depth);
  }
  return absl::OkStatus();
}

core::StatusOr<cv::Mat> ReadImage(const fs::path& path) {
  if (!fs::is_regular_file(path)) {
    return absl::NotFoundError("cannot read " + path.string() + ": no such file");
  }
  // The stored raster, EXIF orientation ignored: the grid the server decodes
  // the recorded frames in and the depth computed from this pair is in.
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  if (image.empty()) {
    return absl::InvalidArgumentError("cannot read " + path.string() + ": not an image");
  }
  return image;
}

core::StatusOr<std::vector<fs::path>> ImageFiles(const fs::path& dir) {
  std::error_code error;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    if (entry.is_regular_file() && IsImage(entry.path())) files.push_back(entry.path());
  }
  if (error) return absl::NotFoundError("cannot read " + dir.string() + ": " + error.message());
  if (files.empty()) {
    return absl::NotFoundError("cannot read " + dir.string() + ": no *.png or *.jpg images in it");
  }
  std::sort(files.begin(), files.end());
  return files;
}

core::StatusOr<std::vector<std::pair<fs::path, fs::path>>> ImagePairs(const fs::path& left_dir,
                                                                      const fs::path& right_dir) {
  PMF_ASSIGN_OR_RETURN(const std::vector<fs::path> lefts, ImageFiles(left_dir));
  PMF_ASSIGN_OR_RETURN(const std::vector<fs::path> rights, ImageFiles(right_dir));
  if (lefts.size() != rights.size()) {
    return absl::InvalidArgumentError(
        left_dir.string() + " has " + std::to_string(lefts.size()) + " images, " +
        right_dir.string() + " " + std::to_string(rights.size()) +
        ": the n-th left image pairs with the n-th right one, in name order");
  }
  std::vector<std::pair<fs::path, fs::path>> pairs;
  for (std::size_t i = 0; i < lefts.size(); ++i) pairs.emplace_back(lefts[i], rights[i]);
  return pairs;
}

core::Status MakeFolder(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    return absl::FailedPreconditionError("cannot make folder " + dir.string() + ": " +
                                         (error ? error.message() : "a file has that name"));
  }
  return absl::OkStatus();
}

}  // namespace pmf::tools
