// What the face stage costs on real photos: the ResNet embedding per face
// (one chip per call and batched), the whole per-face stage from the pose
// stage's keypoints to an embedding matched against a gallery, and the dlib
// HOG / CNN detectors per frame.
//
// Usage (pmf_bench.cc):
//   auto embedder = face::FaceEmbedder::Create({});
//   auto costs = TimeFaceStages(*pose, **embedder, photos, /*runs=*/10, dir, 1000);
//   std::cout << FormatRow("face embed, single", costs.embed_single) << "\n"
//             << FormatRow("face embed, batched", costs.embed_batched) << "\n"
//             << FormatRow("face stage, per face", costs.whole_stage) << "\n";
//   face::FaceDetectorConfig hog;
//   hog.kind = face::FaceDetectorConfig::Kind::kHog;
//   auto hog_ms = TimeFaceDetector(hog, frames_640x480, /*runs=*/5);
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "bench_stats.h"
#include "pmf/core/status.h"
#include "pmf/face/face_detector.h"
#include "pmf/face/face_embedder.h"
#include "pmf/pose/movenet.h"

namespace pmf::bench {

struct FaceStageCosts {
  int faces = 0;               // faces timed per run (keypoint boxes in the photos)
  Summary embed_single;        // [ms] per face: EmbedChips with one aligned chip
  Summary embed_batched;       // [ms] per face: EmbedChips with `batch` chips at once
  int batch = 0;               // chips per batched call
  Summary keypoint_box;        // [ms] per face: FaceBoxFromHead
  Summary embed_observed;      // [ms] per face: Embed = landmarks + chip + embedding
  int gallery_identities = 0;  // identities in the SQLite gallery matched against
  Summary gallery_find;        // [ms] per face: Gallery::Find over all of them
  // keypoint box -> landmarks -> chip -> embedding -> Gallery::Find.
  Summary whole_stage;  // [ms] per face, one face at a time
  // The same for all faces of a frame in one EmbedAll, as Analyze runs it
  // (the faces spread over the embedder's network copies), per face.
  Summary whole_stage_per_frame;  // [ms] per face
};

// Runs the pose stage once per image to get people, then times each face step
// `runs` times per face. The gallery is a real SQLite one under `gallery_dir`
// (emptied first) holding `identities` unit-length random descriptors plus the
// photos' own faces, so some lookups match and the rest scan to the end.
core::StatusOr<FaceStageCosts> TimeFaceStages(pose::MoveNetDetector& pose,
                                              face::FaceEmbedder& embedder,
                                              const std::vector<cv::Mat>& images, int runs,
                                              const std::filesystem::path& gallery_dir,
                                              int identities);

// [ms] per frame of the detector `config` makes, over `frames` x `runs`
// (the first call of each frame warms up and is not counted).
core::StatusOr<Summary> TimeFaceDetector(const face::FaceDetectorConfig& config,
                                         const std::vector<cv::Mat>& frames, int runs);

}  // namespace pmf::bench
