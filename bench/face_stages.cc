#include "face_stages.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <system_error>

#include <opencv2/imgproc.hpp>

#include "pmf/face/keypoint_face_detector.h"
#include "pmf/face_gallery/gallery.h"

namespace pmf::bench {
namespace {

// Random directions on the unit sphere (dlib's descriptors have norm ~1, and
// random ones sit ~1.4 apart: none matches, so Find scans every row); a fixed
// seed so runs compare.
std::vector<face_gallery::Embedding> RandomEmbeddings(int count) {
  std::mt19937 random(20240601);
  std::normal_distribution<float> normal;
  std::vector<face_gallery::Embedding> embeddings(static_cast<std::size_t>(count));
  for (face_gallery::Embedding& embedding : embeddings) {
    float norm = 0;
    for (float& value : embedding) {
      value = normal(random);
      norm += value * value;
    }
    for (float& value : embedding) value /= std::sqrt(norm);
  }
  return embeddings;
}

core::StatusOr<std::unique_ptr<face_gallery::Gallery>> FilledGallery(
    const std::filesystem::path& dir, int identities,
    const std::vector<face_gallery::Embedding>& photo_faces) {
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  face_gallery::GalleryConfig config;
  config.path = dir / "faces.db";
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face_gallery::Gallery> gallery,
                       face_gallery::Gallery::Open(config));
  std::int64_t now_ms = 0;
  for (const face_gallery::Embedding& embedding : RandomEmbeddings(identities)) {
    const std::string name = "bench guest " + std::to_string(now_ms);
    PMF_RETURN_IF_ERROR(gallery->Learn(embedding, name, "", ++now_ms).status());
  }
  for (const face_gallery::Embedding& embedding : photo_faces) {
    PMF_RETURN_IF_ERROR(gallery->Observe(embedding, "", ++now_ms, nullptr).status());
  }
  return gallery;
}

struct Face {
  const cv::Mat* image;
  core::Person person;
  core::Box box;
  cv::Mat chip;
  face_gallery::Embedding embedding;
};

std::vector<Face> FindFaces(pose::MoveNetDetector& pose, face::FaceEmbedder& embedder,
                            const std::vector<cv::Mat>& images) {
  std::vector<Face> faces;
  for (const cv::Mat& image : images) {
    const auto people = pose.Detect(image);
    if (!people.ok()) continue;
    for (const core::Person& person : *people) {
      const auto box = face::FaceBoxFromHead(person, 0.1f);
      if (!box) continue;
      const auto observation = embedder.Embed(image, box->box);
      if (!observation.ok()) continue;
      faces.push_back({&image, person, box->box, observation->chip, observation->embedding});
    }
  }
  return faces;
}

}  // namespace

core::StatusOr<FaceStageCosts> TimeFaceStages(pose::MoveNetDetector& pose,
                                              face::FaceEmbedder& embedder,
                                              const std::vector<cv::Mat>& images, int runs,
                                              const std::filesystem::path& gallery_dir,
                                              int identities) {
  const std::vector<Face> faces = FindFaces(pose, embedder, images);
  FaceStageCosts costs;
  costs.faces = static_cast<int>(faces.size());
  if (faces.empty()) return absl::NotFoundError("no face found in the benchmark photos");
  std::vector<face_gallery::Embedding> photo_faces;
  for (const Face& face : faces) photo_faces.push_back(face.embedding);
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face_gallery::Gallery> gallery,
                       FilledGallery(gallery_dir, identities, photo_faces));
  costs.gallery_identities = static_cast<int>(gallery->size());
  // dlib's default mini-batch: the chips of the photos, repeated up to 16.
  costs.batch = embedder.config().batch_size;
  std::vector<cv::Mat> batch;
  for (int i = 0; i < costs.batch; ++i) batch.push_back(faces[i % faces.size()].chip);

  std::vector<double> single, batched, box, observed, match, whole;
  volatile bool sink = false;  // keeps the lookups from being optimised away
  for (int run = 0; run < runs; ++run) {
    batched.push_back(Time([&] { (void)embedder.EmbedChips(batch); }) / costs.batch);
    for (const Face& face : faces) {
      single.push_back(Time([&] { (void)embedder.EmbedChips({&face.chip, 1}); }));
      box.push_back(Time([&] { (void)face::FaceBoxFromHead(face.person, 0.1f); }));
      observed.push_back(Time([&] { (void)embedder.Embed(*face.image, face.box); }));
      match.push_back(Time([&] { sink = gallery->Find(face.embedding).has_value(); }));
      whole.push_back(Time([&] {
        const auto head = face::FaceBoxFromHead(face.person, 0.1f);
        if (!head) return;
        const auto observation = embedder.Embed(*face.image, head->box);
        if (observation.ok()) sink = gallery->Find(observation->embedding).has_value();
      }));
    }
  }
  // Per frame: every face of one image through one EmbedAll, then matched.
  std::vector<double> per_frame;
  for (int run = 0; run < runs; ++run) {
    for (std::size_t first = 0; first < faces.size();) {
      std::size_t last = first;
      std::vector<core::Person> people;
      while (last < faces.size() && faces[last].image == faces[first].image) {
        people.push_back(faces[last++].person);
      }
      const cv::Mat& image = *faces[first].image;
      const double ms = Time([&] {
        std::vector<core::Box> boxes;
        for (const core::Person& person : people) {
          if (const auto head = face::FaceBoxFromHead(person, 0.1f)) boxes.push_back(head->box);
        }
        const auto observations = embedder.EmbedAll(image, boxes);
        if (!observations.ok()) return;
        for (const auto& observation : *observations) {
          sink = gallery->Find(observation.embedding).has_value();
        }
      });
      per_frame.push_back(ms / static_cast<double>(last - first));
      first = last;
    }
  }
  costs.whole_stage_per_frame = Summarise(per_frame);
  costs.embed_single = Summarise(single);
  costs.embed_batched = Summarise(batched);
  costs.keypoint_box = Summarise(box);
  costs.embed_observed = Summarise(observed);
  costs.gallery_find = Summarise(match);
  costs.whole_stage = Summarise(whole);
  return costs;
}

core::StatusOr<Summary> TimeFaceDetector(const face::FaceDetectorConfig& config,
                                         const std::vector<cv::Mat>& frames, int runs) {
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face::FaceDetector> detector,
                       face::CreateFaceDetector(config));
  std::vector<double> samples;
  for (const cv::Mat& frame : frames) {
    PMF_RETURN_IF_ERROR(detector->Detect(frame, {}).status());  // warm-up
    for (int run = 0; run < runs; ++run) {
      samples.push_back(Time([&] { (void)detector->Detect(frame, {}); }));
    }
  }
  return Summarise(samples);
}

}  // namespace pmf::bench
