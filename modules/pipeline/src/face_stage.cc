#include "pmf/pipeline/face_stage.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"

namespace pmf::pipeline {
namespace {

// [px] Smallest face box embedded: eyes ~3 px apart, below anything the
// quality gate would accept (min_face_px = 24 by default) or dlib's 5-point
// model can place landmarks on.
constexpr float kMinFaceBoxPx = 8.0f;

// An unknown face is carried only while its eyes stay this far under the
// quality gate's min_face_px (18 of 24 px): there an embedding drifts
// 0.15-0.47 from the full-size one (face_quality.h), a face is not learned and
// rarely matched. Near the gate a face passes on one frame and fails on the
// next: carrying "unknown" up to the gate itself, the pan across face-api
// sample2 of tests/server/speed_integration_test.cc gave identities
// consistent with the full mode's on 123 of 140 faces (139 with this margin,
// 140 with the frame-edge rule of InsideFrame too).
constexpr float kUnknownCarriedEyeFraction = 0.75f;

// Whether `box` lies wholly inside a frame of `size`: a face cut by the edge
// gets landmarks (and an eye distance) for the part of it that shows.
bool InsideFrame(const core::Box& box, cv::Size size) {
  return box.x >= 0.0f && box.y >= 0.0f && box.x + box.width <= static_cast<float>(size.width) &&
         box.y + box.height <= static_cast<float>(size.height);
}

// The aligned chip as the identity's thumbnail (a few KB).
std::string Thumbnail(const cv::Mat& chip) {
  std::vector<unsigned char> jpeg;
  if (chip.empty() || !cv::imencode(".jpg", chip, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90})) return {};
  return std::string(jpeg.begin(), jpeg.end());
}

// Who the face is, on a result that already has its box and usability.
void SetMatch(const face_gallery::Match& match, bool learned_now, FaceResult* result) {
  result->identity_id = match.identity.id;
  result->name = match.identity.name;
  result->distance = match.distance;
  result->confidence = match.confidence;
  result->learned_now = learned_now;
}

}  // namespace

core::Status FaceStageConfig::Validate() const {
  PMF_RETURN_IF_ERROR(detector.Validate());
  PMF_RETURN_IF_ERROR(embedder.Validate());
  return quality.Validate();
}

core::StatusOr<std::unique_ptr<FaceStage>> FaceStage::Create(
    const FaceStageConfig& config, face_gallery::Gallery* gallery,
    std::unique_ptr<face::FaceEmbedder> embedder) {
  PMF_RETURN_IF_ERROR(config.Validate());
  if (gallery == nullptr) return absl::InvalidArgumentError("the face stage needs a gallery");
  PMF_ASSIGN_OR_RETURN(auto detector, face::CreateFaceDetector(config.detector));
  if (embedder == nullptr) {
    PMF_ASSIGN_OR_RETURN(embedder, face::FaceEmbedder::Create(config.embedder));
  }
  return std::unique_ptr<FaceStage>(
      new FaceStage(config, std::move(detector), std::move(embedder), gallery));
}

FaceStage::FaceStage(FaceStageConfig config, std::unique_ptr<face::FaceDetector> detector,
                     std::unique_ptr<face::FaceEmbedder> embedder, face_gallery::Gallery* gallery)
    : config_(std::move(config)),
      detector_(std::move(detector)),
      embedder_(std::move(embedder)),
      gallery_(gallery) {}

std::string FaceStage::ModelVersion() const { return embedder_->ModelVersion(); }

core::StatusOr<std::vector<FaceStage::Seen>> FaceStage::Look(
    const cv::Mat& bgr, std::span<const core::Person> people,
    const std::function<bool(const face::FaceBox&)>& embed) {
  PMF_ASSIGN_OR_RETURN(std::vector<face::FaceBox> boxes, detector_->Detect(bgr, people));
  // A face a few pixels across (a walker far away) has no landmarks to find;
  // dropping it here keeps one such person from failing the whole frame.
  std::erase_if(boxes, [](const face::FaceBox& box) {
    return !(box.box.width >= kMinFaceBoxPx && box.box.height >= kMinFaceBoxPx);
  });
  std::vector<bool> wanted;
  wanted.reserve(boxes.size());
  std::vector<core::Box> faces;
  faces.reserve(boxes.size());
  for (const face::FaceBox& box : boxes) {
    wanted.push_back(embed == nullptr || embed(box));
    if (wanted.back()) faces.push_back(box.box);
  }
  PMF_ASSIGN_OR_RETURN(std::vector<face::FaceObservation> observations,
                       embedder_->EmbedAll(bgr, faces));
  if (observations.size() != faces.size()) {
    return absl::InternalError(absl::StrCat("the face embedder returned ", observations.size(),
                                            " observations for ", faces.size(), " faces"));
  }
  std::vector<Seen> seen;
  seen.reserve(boxes.size());
  std::size_t next = 0;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    if (!wanted[b]) {
      seen.push_back({boxes[b], {}, {}, /*embedded=*/false});
      continue;
    }
    face::Quality quality =
        face::AssessQuality(observations[next], boxes[b].confidence, config_.quality);
    seen.push_back({boxes[b], std::move(observations[next]), std::move(quality)});
    ++next;
  }
  return seen;
}

bool FaceStage::StillCarried(const FaceResult& earlier, const core::Box& now) const {
  if (!earlier.identity_id.empty()) return true;
  // eye_px 0: cut by the frame's edge when computed, its landmarks unreliable.
  if (!(earlier.box.height > 0.0f) || !(earlier.eye_px > 0.0f)) return false;
  const float eye_px_now = earlier.eye_px * now.height / earlier.box.height;
  return eye_px_now < kUnknownCarriedEyeFraction * config_.quality.min_face_px;
}

core::StatusOr<std::vector<PersonFace>> FaceStage::Run(
    const cv::Mat& bgr, std::span<const core::Person> people, std::int64_t now_ms,
    std::span<const std::optional<FaceResult>> carry, std::span<const std::string> expected) {
  auto carry_of = [&](int person) -> const FaceResult* {
    const auto index = static_cast<std::size_t>(person);
    if (person < 0 || index >= carry.size() || !carry[index]) return nullptr;
    return &*carry[index];
  };
  auto embed = [&](const face::FaceBox& box) {
    const FaceResult* earlier = carry_of(box.person_index);
    return earlier == nullptr || !StillCarried(*earlier, box.box);
  };
  PMF_ASSIGN_OR_RETURN(std::vector<Seen> seen, Look(bgr, people, embed));
  // The faces embedded on this frame go to the gallery together, so that two
  // of them never get one identity, nor one a carried person already has.
  auto expected_of = [&](int person) -> std::string_view {
    const auto index = static_cast<std::size_t>(person);
    // A view of the caller's string, never of a temporary copy.
    return person < 0 || index >= expected.size() ? std::string_view()
                                                  : std::string_view(expected[index]);
  };
  std::vector<face_gallery::Gallery::Sighting> sightings;
  // Owned here and viewed by sightings: reserved, so no view moves.
  std::vector<std::string> thumbnails;
  thumbnails.reserve(seen.size());
  std::vector<std::string> carried_ids;
  for (const Seen& face : seen) {
    if (!face.embedded) {
      const FaceResult* earlier = carry_of(face.box.person_index);
      if (!earlier->identity_id.empty()) carried_ids.push_back(earlier->identity_id);
      continue;
    }
    // Only a face that passes the gate may teach the gallery anything.
    thumbnails.push_back(face.quality.usable ? Thumbnail(face.observation.chip) : std::string());
    sightings.push_back({face.observation.embedding, thumbnails.back(), face.quality.usable,
                         expected_of(face.box.person_index)});
  }
  PMF_ASSIGN_OR_RETURN(const std::vector<face_gallery::Gallery::Sighted> sighted,
                       gallery_->ObserveFrame(sightings, carried_ids, now_ms));
  std::vector<PersonFace> results;
  std::size_t next = 0;
  for (const Seen& face : seen) {
    if (!face.embedded) {
      FaceResult result = *carry_of(face.box.person_index);
      if (result.box.height > 0.0f) result.eye_px *= face.box.box.height / result.box.height;
      result.box = face.box.box;  // where the face is now
      results.push_back({face.box.person_index, std::move(result), /*carried=*/true});
      continue;
    }
    FaceResult result;
    result.box = face.box.box;
    result.usable = face.quality.usable;
    result.eye_px = InsideFrame(face.box.box, bgr.size()) ? face.quality.face_px : 0.0f;
    const face_gallery::Gallery::Sighted& who = sighted[next++];
    if (who.match) SetMatch(*who.match, who.learned_now, &result);
    results.push_back({face.box.person_index, std::move(result), /*carried=*/false});
  }
  return results;
}

core::StatusOr<face_gallery::Identity> FaceStage::Learn(const cv::Mat& bgr,
                                                        std::span<const core::Person> people,
                                                        std::string_view name,
                                                        std::optional<core::Box> hint,
                                                        std::int64_t now_ms) {
  PMF_RETURN_IF_ERROR(face_gallery::ValidateName(name));
  PMF_ASSIGN_OR_RETURN(std::vector<Seen> seen, Look(bgr, people));
  const Seen* chosen = nullptr;
  if (hint) {
    double best = 0.0;
    for (const Seen& face : seen) {
      const double overlap = core::IntersectionOverUnion(face.box.box, *hint);
      if (overlap > best) {
        best = overlap;
        chosen = &face;
      }
    }
    if (chosen == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("no face overlaps face_bbox; ", seen.size(), " face(s) found in the image"));
    }
    if (!chosen->quality.usable) {
      return absl::InvalidArgumentError(
          absl::StrCat("the face in face_bbox is not usable: ", chosen->quality.reason));
    }
  } else {
    std::vector<const Seen*> usable;
    std::string reasons;
    for (const Seen& face : seen) {
      if (face.quality.usable) {
        usable.push_back(&face);
      } else {
        absl::StrAppend(&reasons, reasons.empty() ? "" : "; ", face.quality.reason);
      }
    }
    if (usable.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("no usable face in the image (", seen.size(), " found",
                       reasons.empty() ? "" : ": " + reasons, "); LearnFace needs one clear face"));
    }
    if (usable.size() > 1) {
      return absl::InvalidArgumentError(absl::StrCat(
          usable.size(), " usable faces in the image; send one face or set face_bbox"));
    }
    chosen = usable.front();
  }
  return gallery_->Learn(chosen->observation.embedding, name, Thumbnail(chosen->observation.chip),
                         now_ms);
}

}  // namespace pmf::pipeline
