#include "server/face_rpcs.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include "server/proto_convert.h"

namespace pmf::server {
namespace {

// The face box the client points at, if any; INVALID_ARGUMENT for one that
// is not a box.
core::StatusOr<std::optional<core::Box>> FaceHint(const pmf::v1::LearnFaceRequest& request) {
  if (!request.has_face_bbox()) return std::optional<core::Box>();
  const auto& b = request.face_bbox();
  if (!(b.width() > 0 && b.height() > 0) || !std::isfinite(b.x()) || !std::isfinite(b.y())) {
    return absl::InvalidArgumentError(
        "face_bbox needs a finite position and a positive width and height");
  }
  return std::optional<core::Box>(core::Box{b.x(), b.y(), b.width(), b.height()});
}

}  // namespace

FaceRpcs::FaceRpcs(core::StatusOr<face_gallery::Gallery*> gallery,
                   core::StatusOr<pipeline::Pipeline*> pipeline, core::ImageLimits limits,
                   AnalysisAdmission& admission)
    : gallery_(std::move(gallery)),
      pipeline_(std::move(pipeline)),
      limits_(limits),
      admission_(admission) {}

core::Status FaceRpcs::Learn(const grpc::ServerContext& context,
                             const pmf::v1::LearnFaceRequest& request,
                             pmf::v1::FaceIdentity* response) {
  const auto call_start = std::chrono::steady_clock::now();
  if (request.name().empty()) return absl::InvalidArgumentError("LearnFace needs a name");
  PMF_RETURN_IF_ERROR(face_gallery::ValidateName(request.name()));
  PMF_ASSIGN_OR_RETURN(const std::optional<core::Box> hint, FaceHint(request));
  const AnalysisAdmission::Deadline deadline = admission_.DeadlineFor(context, call_start);
  const InflightLimit::Slot slot(admission_.slots(), deadline.at);
  if (!slot.acquired()) return admission_.Busy(slot, deadline);
  PMF_ASSIGN_OR_RETURN(const cv::Mat image, ImageFromImageData(request.image(), limits_));
  PMF_ASSIGN_OR_RETURN(pipeline::Pipeline * pipeline, pipeline_);
  PMF_ASSIGN_OR_RETURN(const face_gallery::Identity learned,
                       pipeline->LearnFace(image, request.name(), hint, NowMs()));
  ToProto(learned, response);
  spdlog::info("LearnFace: {} is identity {}", learned.name, learned.id);
  return absl::OkStatus();
}

core::Status FaceRpcs::List(pmf::v1::ListFacesResponse* response) {
  PMF_ASSIGN_OR_RETURN(face_gallery::Gallery * gallery, gallery_);
  PMF_ASSIGN_OR_RETURN(const std::vector<face_gallery::Identity> identities, gallery->List());
  for (const face_gallery::Identity& identity : identities)
    ToProto(identity, response->add_faces());
  return absl::OkStatus();
}

core::Status FaceRpcs::Rename(const pmf::v1::RenameFaceRequest& request,
                              pmf::v1::FaceIdentity* response) {
  if (request.identity_id().empty() || request.name().empty()) {
    return absl::InvalidArgumentError("RenameFace needs an identity_id and a name");
  }
  PMF_ASSIGN_OR_RETURN(face_gallery::Gallery * gallery, gallery_);
  PMF_ASSIGN_OR_RETURN(const face_gallery::Identity renamed,
                       gallery->Rename(request.identity_id(), request.name()));
  ToProto(renamed, response);
  return absl::OkStatus();
}

core::Status FaceRpcs::Forget(const pmf::v1::ForgetFaceRequest& request,
                              pmf::v1::ForgetFaceResponse* response) {
  if (request.identity_id().empty()) {
    return absl::InvalidArgumentError("ForgetFace needs an identity_id");
  }
  PMF_ASSIGN_OR_RETURN(face_gallery::Gallery * gallery, gallery_);
  PMF_ASSIGN_OR_RETURN(const face_gallery::Identity known, gallery->Get(request.identity_id()));
  PMF_RETURN_IF_ERROR(gallery->Forget(request.identity_id()));
  // Every stored embedding carries its face crop (a thumbnail) in the same row.
  response->set_removed_embeddings(known.embeddings);
  response->set_removed_crops(known.embeddings);
  spdlog::info("ForgetFace: identity {} and its {} embeddings removed", known.id, known.embeddings);
  return absl::OkStatus();
}

core::Status FaceRpcs::Thumbnail(const pmf::v1::GetFaceThumbnailRequest& request,
                                 pmf::v1::FaceThumbnail* response) {
  if (request.identity_id().empty()) {
    return absl::InvalidArgumentError("GetFaceThumbnail needs an identity_id");
  }
  PMF_ASSIGN_OR_RETURN(face_gallery::Gallery * gallery, gallery_);
  PMF_ASSIGN_OR_RETURN(face_gallery::StoredThumbnail crop,
                       gallery->Thumbnail(request.identity_id()));
  response->set_identity_id(request.identity_id());
  response->set_jpeg(std::move(crop.jpeg));
  *response->mutable_seen() =
      google::protobuf::util::TimeUtil::MillisecondsToTimestamp(crop.seen_ms);
  return absl::OkStatus();
}

core::Status FaceRpcs::SetAutoLearn(const pmf::v1::SetAutoLearnRequest& request,
                                    pmf::v1::SetAutoLearnResponse* response) {
  PMF_ASSIGN_OR_RETURN(face_gallery::Gallery * gallery, gallery_);
  PMF_RETURN_IF_ERROR(gallery->SetAutoLearn(request.enabled()));
  response->set_enabled(gallery->auto_learn());
  return absl::OkStatus();
}

}  // namespace pmf::server
