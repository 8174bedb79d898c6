// pmf.v1.PersonFollowing: target models (TargetStore), Identify and the
// Follow stream (following::FollowSession). Converts and delegates; the
// algorithms are in modules/following, modules/target_id and modules/follow. Sync API, for the same
// reasons as PeopleService. CreateTargetModel builds the model frame by
// frame within one server-wide TurnMemoryBudget (docs/following.md, Memory).
#pragma once

#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "pmf/core/image.h"
#include "pmf/following/follow_session.h"
#include "pmf/following/following_config.h"
#include "pmf/following/target_store.h"
#include "pmf/following/turn_memory_budget.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/v1/following.grpc.pb.h"
#include "server/access.h"
#include "server/analysis_admission.h"

namespace pmf::server {

class FollowingService final : public pmf::v1::PersonFollowing::Service {
 public:
  // `store` null: model RPCs answer FAILED_PRECONDITION with `store_status`.
  // `pipeline` (outliving the service) null: Follow and the people search
  // answer FAILED_PRECONDITION. Every call must pass `access`.
  // The calls that decode images take `admission`'s slots and deadlines, the
  // same ones as PeopleManagement's Analyze (outliving the service):
  // Identify as one call, Follow per frame, CreateTargetModel as one call
  // (following_service.cc says why).
  FollowingService(core::StatusOr<std::unique_ptr<following::TargetStore>> store,
                   pipeline::Pipeline* pipeline, following::FollowingConfig config,
                   core::ImageLimits limits, AnalysisAdmission& admission, TokenCheck access = {});

  grpc::Status CreateTargetModel(grpc::ServerContext* context,
                                 grpc::ServerReader<pmf::v1::TargetFrame>* reader,
                                 pmf::v1::TargetModel* response) override;
  grpc::Status ListTargetModels(grpc::ServerContext* context,
                                const pmf::v1::ListTargetModelsRequest* request,
                                pmf::v1::ListTargetModelsResponse* response) override;
  grpc::Status DeleteTargetModel(grpc::ServerContext* context,
                                 const pmf::v1::DeleteTargetModelRequest* request,
                                 pmf::v1::DeleteTargetModelResponse* response) override;
  grpc::Status Identify(grpc::ServerContext* context, const pmf::v1::IdentifyRequest* request,
                        pmf::v1::IdentifyResponse* response) override;
  grpc::Status Follow(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<pmf::v1::FollowCommand, pmf::v1::FollowFrame>* stream) override;

 private:
  core::StatusOr<following::TargetStore*> Store();
  // CreateTargetModel's turn and model; the call checks afterwards that its
  // client is still there to receive it.
  grpc::Status BuildTargetModel(grpc::ServerContext* context,
                                grpc::ServerReader<pmf::v1::TargetFrame>* reader,
                                pmf::v1::TargetModel* response);
  // CANCELLED, and the model deleted, when the client is gone.
  grpc::Status ForgetIfUnclaimed(const grpc::ServerContext& context, const std::string& model_id);
  // The turn, frame by frame into a TurnBuilder under the turn memory
  // budget, and the model saved in `store`.
  core::StatusOr<following::TargetModelInfo> BuildFromTurn(
      grpc::ServerContext& context, grpc::ServerReader<pmf::v1::TargetFrame>* reader,
      following::TargetStore& store);
  grpc::Status FollowStream(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<pmf::v1::FollowCommand, pmf::v1::FollowFrame>* stream);
  // One Follow frame under an analysis slot, released before the command is
  // written (a slow reader must not hold it).
  core::StatusOr<pmf::v1::FollowCommand> StepFrame(const grpc::ServerContext& context,
                                                   following::FollowSession& session,
                                                   const pmf::v1::FollowFrame& frame);

  core::StatusOr<std::unique_ptr<following::TargetStore>> store_;
  pipeline::Pipeline* pipeline_;
  following::FollowingConfig config_;
  core::ImageLimits limits_;
  AnalysisAdmission& admission_;
  TokenCheck access_;
  // Shared by every CreateTargetModel (following.max_turn_memory_mb).
  following::TurnMemoryBudget turn_budget_;
};

}  // namespace pmf::server
