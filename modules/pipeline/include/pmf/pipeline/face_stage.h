// The face stage of a frame (reference.md 3.6): face boxes (from the pose
// stage's head keypoints by default), 5-point alignment, 128-D embedding,
// a quality gate, and the gallery: the nearest identity within the match
// threshold, or a new identity learned on the spot when auto-learn is on and
// the face passes the gate. LearnFace names the one usable face of an image.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/face/face_detector.h"
#include "pmf/face/face_embedder.h"
#include "pmf/face/face_quality.h"
#include "pmf/face_gallery/gallery.h"

namespace pmf::pipeline {

struct FaceStageConfig {
  face::FaceDetectorConfig detector;  // default: head keypoints
  face::FaceEmbedderConfig embedder;  // default model paths under core::ModelsDir()/dlib
  face::QualityConfig quality;        // a face is learned only when it passes
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    detector.VisitFields(f);
    quality.VisitFields(f);
    embedder.VisitFields(f);
  }
  core::Status Validate() const;
};

// What the face stage says about one person (Person.face on the wire).
struct FaceResult {
  core::Box box;            // [px]
  std::string identity_id;  // empty: matched nobody and was not learned
  std::string name;         // empty: unnamed identity, or none
  float distance = 0.0f;    // L2 to the nearest identity (0 when learned now)
  float confidence = 0.0f;  // [0, 1] face_gallery::Match::confidence
  bool learned_now = false;
  bool usable = false;  // passed the quality gate
  // [px] eye-to-eye distance (face::Quality::face_px) when computed, 0 for a
  // face cut by the frame's edge; on a carried result, scaled by how the face
  // box has grown since.
  float eye_px = 0.0f;
};

// One face found on a frame: whose, what it says, and whether that result was
// carried from an earlier frame instead of computed on this one.
struct PersonFace {
  int person = -1;  // index into the people Run was given
  FaceResult result;
  bool carried = false;
};

class FaceStage {
 public:
  // `gallery` outlives the stage; FAILED_PRECONDITION naming scripts/setup
  // when a model file is missing. `embedder` null: dlib's ResNet as
  // `config.embedder` says (face::FaceEmbedder::Create).
  static core::StatusOr<std::unique_ptr<FaceStage>> Create(
      const FaceStageConfig& config, face_gallery::Gallery* gallery,
      std::unique_ptr<face::FaceEmbedder> embedder = nullptr);

  // One result per face found; thread-safe.
  // `carry` (empty, or one per person): a person with a result there whose
  // face is found again gets that result with this frame's box, without an
  // embedding or a gallery match; except a carried "unknown" whose face has
  // grown enough to pass the size gate now (StillCarried), which is looked at
  // again so that it may be learned. `expected` (empty, or one per person): the
  // identity a stream saw that person as a moment ago, for the gallery's
  // tracked_match_threshold.
  core::StatusOr<std::vector<PersonFace>> Run(const cv::Mat& bgr,
                                              std::span<const core::Person> people,
                                              std::int64_t now_ms,
                                              std::span<const std::optional<FaceResult>> carry = {},
                                              std::span<const std::string> expected = {});

  // The face to learn: the one overlapping `hint` most, else the one usable
  // face. INVALID_ARGUMENT naming what was found when there is no usable face
  // or several and no hint.
  core::StatusOr<face_gallery::Identity> Learn(const cv::Mat& bgr,
                                               std::span<const core::Person> people,
                                               std::string_view name, std::optional<core::Box> hint,
                                               std::int64_t now_ms);

  std::string ModelVersion() const;

 private:
  FaceStage(FaceStageConfig config, std::unique_ptr<face::FaceDetector> detector,
            std::unique_ptr<face::FaceEmbedder> embedder, face_gallery::Gallery* gallery);

  struct Seen {
    face::FaceBox box;
    face::FaceObservation observation;
    face::Quality quality;
    bool embedded = true;
  };
  // Faces of `people`; embedded unless `embed` (null = all) says no for the
  // face (then observation and quality stay empty).
  core::StatusOr<std::vector<Seen>> Look(
      const cv::Mat& bgr, std::span<const core::Person> people,
      const std::function<bool(const face::FaceBox&)>& embed = nullptr);
  // Whether `earlier`, carried to a person whose face is `now`, still holds:
  // a known identity does (its re-check is the stream memory's); an unknown
  // one only while the face, scaled from its size then, stays below the
  // quality gate's min_face_px (it could not be learned or matched well).
  bool StillCarried(const FaceResult& earlier, const core::Box& now) const;

  FaceStageConfig config_;
  std::unique_ptr<face::FaceDetector> detector_;
  std::unique_ptr<face::FaceEmbedder> embedder_;
  face_gallery::Gallery* gallery_;
};

}  // namespace pmf::pipeline
