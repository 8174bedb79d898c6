// The face gallery RPCs: learn a face from an image, list, rename and forget
// identities, switch auto-learning.
#pragma once

#include <grpcpp/grpcpp.h>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/v1/people_service.pb.h"
#include "server/analysis_admission.h"

namespace pmf::server {

class FaceRpcs {
 public:
  // `gallery` and `pipeline` hold why there is none when they did not load
  // (the calls needing them then answer FAILED_PRECONDITION with that).
  // Everything pointed to must outlive this.
  FaceRpcs(core::StatusOr<face_gallery::Gallery*> gallery,
           core::StatusOr<pipeline::Pipeline*> pipeline, core::ImageLimits limits,
           AnalysisAdmission& admission);

  // Holds an analysis slot while it finds the face.
  core::Status Learn(const grpc::ServerContext& context, const pmf::v1::LearnFaceRequest& request,
                     pmf::v1::FaceIdentity* response);
  core::Status List(pmf::v1::ListFacesResponse* response);
  core::Status Rename(const pmf::v1::RenameFaceRequest& request, pmf::v1::FaceIdentity* response);
  core::Status Forget(const pmf::v1::ForgetFaceRequest& request,
                      pmf::v1::ForgetFaceResponse* response);
  core::Status Thumbnail(const pmf::v1::GetFaceThumbnailRequest& request,
                         pmf::v1::FaceThumbnail* response);
  core::Status SetAutoLearn(const pmf::v1::SetAutoLearnRequest& request,
                            pmf::v1::SetAutoLearnResponse* response);

 private:
  core::StatusOr<face_gallery::Gallery*> gallery_;
  core::StatusOr<pipeline::Pipeline*> pipeline_;
  core::ImageLimits limits_;
  AnalysisAdmission& admission_;
};

}  // namespace pmf::server
