#include "dlib_face_detectors.h"

#include <exception>
#include <filesystem>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <dlib/dnn.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

#include "dlib_image.h"
#include "pmf/core/paths.h"

namespace pmf::face {
namespace {

// The MMOD face detector exactly as dlib's examples/dnn_mmod_face_detection_ex.cpp
// declares it: deserialize() needs the very same layer types.
template <long num_filters, typename SUBNET>
using con5d = dlib::con<num_filters, 5, 5, 2, 2, SUBNET>;
template <long num_filters, typename SUBNET>
using con5 = dlib::con<num_filters, 5, 5, 1, 1, SUBNET>;
template <typename SUBNET>
using downsampler = dlib::relu<dlib::affine<
    con5d<32, dlib::relu<dlib::affine<con5d<32, dlib::relu<dlib::affine<con5d<16, SUBNET>>>>>>>>>;
template <typename SUBNET>
using rcon5 = dlib::relu<dlib::affine<con5<45, SUBNET>>>;
using MmodNet = dlib::loss_mmod<dlib::con<
    1, 9, 9, 1, 1,
    rcon5<rcon5<rcon5<downsampler<dlib::input_rgb_image_pyramid<dlib::pyramid_down<6>>>>>>>>;

// x2 per step, as face_recognition's number_of_times_to_upsample does
// (dlib::pyramid_up); returns the factor to map boxes back.
double Upsample(int times, dlib::matrix<dlib::rgb_pixel>* image) {
  double scale = 1.0;
  for (int i = 0; i < times; ++i) {
    dlib::pyramid_up(*image);
    scale *= 0.5;
  }
  return scale;
}

class HogFaceDetector final : public FaceDetector {
 public:
  explicit HogFaceDetector(const FaceDetectorConfig& config)
      : config_(config), detector_(dlib::get_frontal_face_detector()) {}

  core::StatusOr<std::vector<FaceBox>> Detect(const cv::Mat& bgr,
                                              std::span<const core::Person> people) override {
    PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "HOG face detection"));
    std::vector<FaceBox> faces;
    try {
      dlib::matrix<dlib::rgb_pixel> image = ToRgbMatrix(bgr);
      const double scale = Upsample(config_.upsample, &image);
      std::vector<dlib::rect_detection> detections;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        detector_(image, detections);
      }
      for (const dlib::rect_detection& detection : detections) {
        FaceBox face{FromDlibRect(detection.rect, scale),
                     static_cast<float>(detection.detection_confidence)};
        face.person_index = PersonWithHeadIn(face.box, people, config_.min_keypoint_score);
        faces.push_back(face);
      }
    } catch (const std::exception& e) {
      return absl::InternalError(std::string("dlib HOG face detection failed: ") + e.what());
    }
    return faces;
  }
  std::string_view Name() const override { return "hog"; }

 private:
  FaceDetectorConfig config_;
  std::mutex mutex_;  // the detector's scanner keeps per-call state
  dlib::frontal_face_detector detector_;
};

class CnnFaceDetector final : public FaceDetector {
 public:
  CnnFaceDetector(const FaceDetectorConfig& config, std::unique_ptr<MmodNet> net)
      : config_(config), net_(std::move(net)) {}

  core::StatusOr<std::vector<FaceBox>> Detect(const cv::Mat& bgr,
                                              std::span<const core::Person> people) override {
    PMF_RETURN_IF_ERROR(CheckBgrImage(bgr, "CNN face detection"));
    std::vector<FaceBox> faces;
    try {
      dlib::matrix<dlib::rgb_pixel> image = ToRgbMatrix(bgr);
      const double scale = Upsample(config_.upsample, &image);
      std::vector<dlib::mmod_rect> detections;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        detections = (*net_)(image);
      }
      for (const dlib::mmod_rect& detection : detections) {
        FaceBox face{FromDlibRect(detection.rect, scale),
                     static_cast<float>(detection.detection_confidence)};
        face.person_index = PersonWithHeadIn(face.box, people, config_.min_keypoint_score);
        faces.push_back(face);
      }
    } catch (const std::exception& e) {
      return absl::InternalError(std::string("dlib CNN face detection failed: ") + e.what());
    }
    return faces;
  }
  std::string_view Name() const override { return "cnn"; }

 private:
  FaceDetectorConfig config_;
  std::mutex mutex_;  // a dlib net holds its activations: one forward at a time
  std::unique_ptr<MmodNet> net_;
};

}  // namespace

core::StatusOr<std::unique_ptr<FaceDetector>> CreateHogFaceDetector(
    const FaceDetectorConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  try {
    return std::unique_ptr<FaceDetector>(new HogFaceDetector(config));
  } catch (const std::exception& e) {
    return absl::InternalError(std::string("dlib HOG face detector: ") + e.what());
  }
}

core::StatusOr<std::unique_ptr<FaceDetector>> CreateCnnFaceDetector(
    const FaceDetectorConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  const std::string path =
      config.cnn_model_path.empty()
          ? (core::ModelsDir() / "dlib" / "mmod_human_face_detector.dat").string()
          : config.cnn_model_path;
  if (!std::filesystem::is_regular_file(path)) {
    return absl::FailedPreconditionError("CNN face detector model " + path +
                                         " not found; run scripts/setup");
  }
  auto net = std::make_unique<MmodNet>();
  try {
    dlib::deserialize(path) >> *net;
  } catch (const std::exception& e) {
    return absl::FailedPreconditionError("cannot load CNN face detector model " + path + ": " +
                                         e.what());
  }
  return std::unique_ptr<FaceDetector>(new CnnFaceDetector(config, std::move(net)));
}

}  // namespace pmf::face
