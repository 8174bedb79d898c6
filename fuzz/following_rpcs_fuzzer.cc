// libFuzzer target: every pmf.v1.PersonFollowing RPC of a real server (real
// models, stereo depth) with hostile requests. Input format: rpc_harness.h.
// Seeds name kSeedModelId, which becomes the id of a real model made at start
// (seed_model.h), so Identify and Follow get past the model lookup.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz/rpc_harness.h"
#include "fuzz/seed_model.h"
#include "pmf/v1/following.grpc.pb.h"

namespace {

// Byte 0 picks one: the unary methods by index, then the two streams.
const pmf::fuzz::UnaryMethod kUnaryMethods[] = {
    {"/pmf.v1.PersonFollowing/ListTargetModels",
     &pmf::fuzz::Parses<pmf::v1::ListTargetModelsRequest>},
    {"/pmf.v1.PersonFollowing/DeleteTargetModel",
     &pmf::fuzz::Parses<pmf::v1::DeleteTargetModelRequest>},
    {"/pmf.v1.PersonFollowing/Identify", &pmf::fuzz::Parses<pmf::v1::IdentifyRequest>},
};
constexpr std::size_t kCreateTargetModel = std::size(kUnaryMethods);
constexpr std::size_t kFollow = kCreateTargetModel + 1;
constexpr std::size_t kRpcCount = kFollow + 1;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pmf::fuzz::FuzzCall call = pmf::fuzz::ParseFuzzCall(std::span(data, size));
  for (std::string& message : call.messages) {
    pmf::fuzz::SubstituteModelId(pmf::fuzz::FuzzTargetModelId(), message);
  }
  const auto channel = pmf::fuzz::FuzzServerChannel();
  const std::size_t rpc = call.rpc % kRpcCount;
  if (rpc < std::size(kUnaryMethods)) {
    pmf::fuzz::CallUnary(*channel, kUnaryMethods[rpc], call);
    return 0;
  }
  const auto stub = pmf::v1::PersonFollowing::NewStub(channel);
  if (rpc == kCreateTargetModel) {
    pmf::fuzz::DriveClientStream<pmf::v1::TargetFrame, pmf::v1::TargetModel>(
        "CreateTargetModel", call, [&](grpc::ClientContext* context, pmf::v1::TargetModel* model) {
          return stub->CreateTargetModel(context, model);
        });
  } else {
    pmf::fuzz::DriveBidiStream<pmf::v1::FollowFrame, pmf::v1::FollowCommand>(
        "Follow", call, [&](grpc::ClientContext* context) { return stub->Follow(context); });
  }
  return 0;
}
