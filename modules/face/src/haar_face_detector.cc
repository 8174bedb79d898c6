#include "haar_face_detector.h"

#include <filesystem>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

namespace pmf::face {
namespace {

class HaarFaceDetector final : public FaceDetector {
 public:
  HaarFaceDetector(const FaceDetectorConfig& config, cv::CascadeClassifier cascade)
      : config_(config), cascade_(std::move(cascade)) {}

  // As the original: grey image, detectMultiScale(grey, 1.3, 5).
  core::StatusOr<std::vector<FaceBox>> Detect(const cv::Mat& bgr,
                                              std::span<const core::Person> people) override {
    PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "Haar face detection"));
    std::vector<cv::Rect> rects;
    try {
      cv::Mat grey;
      cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
      std::lock_guard<std::mutex> lock(mutex_);
      cascade_.detectMultiScale(grey, rects, config_.haar_scale_factor, config_.haar_min_neighbors);
    } catch (const cv::Exception& e) {
      return absl::InternalError(std::string("Haar face detection failed: ") + e.what());
    }
    std::vector<FaceBox> faces;
    for (const cv::Rect& rect : rects) {
      // The cascade gives no score: every hit it keeps counts as certain.
      FaceBox face{{static_cast<float>(rect.x), static_cast<float>(rect.y),
                    static_cast<float>(rect.width), static_cast<float>(rect.height)},
                   1.0f};
      face.person_index = PersonWithHeadIn(face.box, people, config_.min_keypoint_score);
      faces.push_back(face);
    }
    return faces;
  }
  std::string_view Name() const override { return "haar"; }

 private:
  FaceDetectorConfig config_;
  std::mutex mutex_;  // detectMultiScale is not safe to call concurrently on one classifier
  cv::CascadeClassifier cascade_;
};

}  // namespace

core::StatusOr<std::unique_ptr<FaceDetector>> CreateHaarFaceDetector(
    const FaceDetectorConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  const std::string path =
      config.haar_cascade_path.empty() ? kDefaultHaarCascade : config.haar_cascade_path;
  if (!std::filesystem::is_regular_file(path)) {
    return absl::FailedPreconditionError("Haar cascade " + path +
                                         " not found; run scripts/setup (Debian opencv-data)");
  }
  cv::CascadeClassifier cascade;
  try {
    if (!cascade.load(path)) {
      return absl::FailedPreconditionError("cannot load Haar cascade " + path);
    }
  } catch (const cv::Exception& e) {
    return absl::FailedPreconditionError("cannot load Haar cascade " + path + ": " + e.what());
  }
  return std::unique_ptr<FaceDetector>(new HaarFaceDetector(config, std::move(cascade)));
}

}  // namespace pmf::face
