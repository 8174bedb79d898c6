// Composes the stages that run on one frame: pose, then per person position,
// posture, arm gestures and clothing colours. Knows nothing of gRPC: the
// server converts requests into a BGR image plus AnalyzeOptions and this
// result into a response.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/color/clothing.h"
#include "pmf/color/dominant_colors.h"
#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/geometry/calibration_profile.h"
#include "pmf/geometry/camera.h"
#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/gesture.h"
#include "pmf/geometry/position.h"
#include "pmf/geometry/posture.h"
#include "pmf/geometry/stature.h"
#include "pmf/pipeline/face_stage.h"
#include "pmf/pipeline/stream_memory.h"
#include "pmf/pose/far_people.h"
#include "pmf/pose/movenet.h"
#include "pmf/pose/small_people.h"
#include "pmf/social/attention.h"
#include "pmf/social/head_orientation.h"

namespace pmf::pipeline {

struct PipelineConfig {
  pose::MoveNetConfig pose;
  pose::FarPeopleConfig far_people;      // tiles for people the whole frame misses
  pose::SmallPeopleConfig small_people;  // second look at people seen small
  geometry::PositionConfig position;
  geometry::PostureConfig posture;
  geometry::GestureConfig gestures;
  color::ColorConfig color;
  FaceStageConfig face;               // runs only when the pipeline is given a gallery
  geometry::StatureConfig stature;    // social cues: body height
  social::AttentionConfig attention;  // social cues: facing the camera
  // [m] height of the camera's optical centre above the floor when a request
  // names none (Pepper's head camera); the body height uses it.
  double camera_height_m = geometry::kPepperCameraHeightM;
  // [deg] horizontal field of view of the camera when a request names none
  // (Pepper's head camera, reference.md 3.2).
  double horizontal_fov_deg = geometry::kPepperHorizontalFovDeg;
  // Calibration profiles a request may name (AnalyzeOptions::calibration_profile).
  std::map<std::string, geometry::CalibrationProfile> profiles;
  // Name in `profiles` used when a request names none; empty = the
  // anthropometric average-adult profile (geometry::DefaultProfile) for the
  // request's camera.
  std::string default_profile;
  // A frame showing more people than this is refused (RESOURCE_EXHAUSTED)
  // before any per-person stage runs: each person costs a face pass and two
  // colour clusterings, so a crowd would hold a slot for seconds. 0 = no cap.
  // 64 is far above what one camera frame of a robot shows (vtest's busiest
  // frame has 9).
  int max_people_per_frame = 64;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("limits.max_people_per_frame", max_people_per_frame);
    f.Section("pose", pose);
    f.Prefix("pose.far_people_", far_people);
    f.Prefix("pose.second_look_", small_people);
    f("camera.horizontal_fov_deg", horizontal_fov_deg);
    f("camera.default_profile", default_profile);
    f("camera.height_m", camera_height_m);
    f.Section("position", position);
    f.Section("posture", posture);
    f.Section("gestures", gestures);
    f.Section("clothing", color);
    f.Section("social", stature);
    f.Prefix("social.attention_", attention);
    f.Section("faces", face);
  }
  core::Status Validate() const;
};

// Which per-person stages to run; pose always runs.
struct Features {
  bool position = true;
  bool posture = true;
  bool gestures = true;
  bool clothing = true;
  bool face = true;
  bool social = true;  // body height and attention (needs posture: run if not asked)

  // Every per-person stage off: the people's boxes and keypoints only. For a
  // caller that needs little else (Follow adds the clothing stage: SIFT and
  // colours identify its target): the fields are opt-out, so a stage added
  // here later is off for it too.
  static Features PoseOnly() {
    return {.position = false,
            .posture = false,
            .gestures = false,
            .clothing = false,
            .face = false,
            .social = false};
  }
};

struct AnalyzeOptions {
  Features features;
  double horizontal_fov_deg = 0.0;  // [deg] 0 = PipelineConfig::horizontal_fov_deg
  std::string calibration_profile;  // empty = PipelineConfig::default_profile
  double camera_height_m = 0.0;     // [m] 0 = PipelineConfig::camera_height_m
  double camera_pitch_deg = 0.0;    // [deg] > 0 = looking down; 0 = level (geometry/camera.h)
  // [ms] Unix epoch of the frame: the stream memory's clock, and the
  // gallery's first/last seen unless gallery_now_ms is set.
  std::int64_t now_ms = 0;
  // [ms] The server's own clock for the gallery's first/last seen; 0 =
  // now_ms. The gallery outlives streams and forgets the stranger seen
  // longest ago when full: a client's timestamps (a replayed video, robot
  // time from 0) must not decide that.
  std::int64_t gallery_now_ms = 0;
  // The stream's memory of its previous frame (outlives the call); null for
  // a one-off image. Results still valid there are carried unless
  // `recompute_all`; the memory learns this frame either way.
  StreamMemory* memory = nullptr;
  bool recompute_all = false;
  // Checked between stages (a stage itself is not interrupted): past it the
  // analysis stops with DEADLINE_EXCEEDED naming the last stage that ran.
  std::optional<std::chrono::steady_clock::time_point> deadline;
};

struct StageTiming {
  // "pose", "pose_far_people", "pose_small_people", "position", "posture", "gestures", "clothing",
  // "social", "face"
  std::string stage;
  double milliseconds = 0;  // [ms] wall time of that stage for this frame, all people
};

// Everything pmf says about one person. A stage that did not run, or had too
// little of the body to work with, leaves its field empty.
struct PersonAnalysis {
  core::Person body;  // keypoints, box, detection score
  std::optional<geometry::Position> position;
  std::optional<geometry::PostureResult> posture;
  std::optional<geometry::ArmGestures> arms;
  std::optional<color::ClothingColors> shirt;
  std::optional<color::ClothingColors> trousers;
  std::optional<FaceResult> face;
  std::optional<geometry::StatureEstimate> stature;  // unset: not asked, or not measurable
  std::optional<social::Attention> attention;        // unset: not asked, or no head seen
  // Set when `face` was carried from an earlier frame of the stream (not
  // embedded on this one): [ms] since it was computed.
  std::optional<double> face_age_ms;
  // Set when this small person's second look (pose/small_people.h) was
  // skipped on this frame (pipeline/second_look.h): the keypoints and box are
  // the whole-frame pass's and `posture` is the last look's, [ms] old.
  std::optional<double> second_look_age_ms;
  // Set when this far person was carried from an earlier frame's far-people
  // tiles (pipeline/far_people_reuse.h) and not found again on this one: the
  // keypoints and box are that frame's, [ms] old.
  std::optional<double> far_people_age_ms;
};

struct FrameAnalysis {
  std::vector<PersonAnalysis> people;
  int image_width = 0;   // [px]
  int image_height = 0;  // [px]
  std::vector<StageTiming> timings;
  // (model name, version) of each model that ran.
  std::vector<std::pair<std::string, std::string>> model_versions;
};

class Pipeline {
 public:
  // With a `gallery` (outliving the pipeline) the face stage runs too; when
  // its models do not load, the rest works and FaceStatus() says why.
  // `face_embedder` null: dlib's ResNet as `config.face.embedder` says.
  static core::StatusOr<std::unique_ptr<Pipeline>> Create(
      const PipelineConfig& config, face_gallery::Gallery* gallery = nullptr,
      std::unique_ptr<face::FaceEmbedder> face_embedder = nullptr);

  // Thread-safe. `bgr` is 8-bit, 3 channels, non-empty. NOT_FOUND when
  // `options` names a calibration profile the pipeline does not have,
  // INVALID_ARGUMENT for a field of view outside (0, 180) degrees.
  core::StatusOr<FrameAnalysis> Analyze(const cv::Mat& bgr, const AnalyzeOptions& options = {});

  // Names of the calibration profiles requests may use.
  std::vector<std::string> ProfileNames() const;

  // Runs every stage once on a synthetic 640x480 frame with nobody in it,
  // so that a request does not pay for what only a first run costs
  // (docs/speed.md measures the first frames after start-up).
  // The networks' own first-run costs are paid when they are created; this
  // covers the rest of the frame path. Touches no gallery. Thread-safe.
  core::Status WarmUp();
  // Since the last Analyze or WarmUp ended (since Create before any); zero
  // while one is running, so a long request is never taken for idle time.
  std::chrono::steady_clock::duration IdleFor() const;

  // LearnFace: the one usable face of `bgr` (or the one in `hint`) gets
  // `name`. FAILED_PRECONDITION when the face stage is not loaded.
  core::StatusOr<face_gallery::Identity> LearnFace(const cv::Mat& bgr, std::string_view name,
                                                   std::optional<core::Box> hint,
                                                   std::int64_t now_ms);
  // OK when the face stage runs; else why not (no gallery, a missing model).
  core::Status FaceStatus() const;

  // How long each model that loaded took in Create (pmf-server's metrics).
  struct ModelLoad {
    std::string model;    // "pose", "face" (detector and embedder), "face_mesh"
    std::string version;  // as FrameAnalysis::model_versions names it
    double seconds = 0;   // [s]
  };
  const std::vector<ModelLoad>& model_loads() const { return model_loads_; }
  // OK when attention has head angles from the face mesh; else why not (the
  // model is missing: the keypoint cues answer for every face).
  core::Status FaceMeshStatus() const { return face_mesh_status_; }

 private:
  Pipeline(PipelineConfig config, std::unique_ptr<pose::MoveNetDetector> pose,
           core::StatusOr<std::unique_ptr<FaceStage>> face,
           core::StatusOr<std::unique_ptr<face::FaceMesh>> face_mesh);

  // The camera of this frame and the profile scaled to it.
  core::StatusOr<std::pair<geometry::CameraModel, geometry::CalibrationProfile>> CameraFor(
      const cv::Mat& bgr, const AnalyzeOptions& options) const;

  core::StatusOr<FrameAnalysis> AnalyzeFrame(const cv::Mat& bgr, const AnalyzeOptions& options);

  PipelineConfig config_;
  std::unique_ptr<pose::MoveNetDetector> pose_;
  core::StatusOr<std::unique_ptr<FaceStage>> face_;
  core::Status face_mesh_status_;
  social::HeadOrientation head_orientation_;
  // steady_clock ticks when the last analysis ended.
  std::atomic<std::chrono::steady_clock::rep> last_analysis_end_;
  // Analyses running now (requests of several threads and warm-ups).
  std::atomic<int> analyses_running_{0};
  std::vector<ModelLoad> model_loads_;
};

}  // namespace pmf::pipeline
