// libFuzzer target: every pmf.v1.PeopleManagement RPC of a real server
// (real models) with hostile requests. Input format: rpc_harness.h. A crash,
// a sanitizer report or a status no request may cause (CheckStatus) is a
// finding.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz/rpc_harness.h"
#include "pmf/v1/people_service.grpc.pb.h"

namespace {

// Unary methods of pmf.v1.PeopleManagement, by the index in byte 0; index
// kUnaryMethods.size() is StreamAnalyze.
const pmf::fuzz::UnaryMethod kUnaryMethods[] = {
    {"/pmf.v1.PeopleManagement/Analyze", &pmf::fuzz::Parses<pmf::v1::AnalyzeRequest>},
    {"/pmf.v1.PeopleManagement/ListTrackedPeople",
     &pmf::fuzz::Parses<pmf::v1::ListTrackedPeopleRequest>},
    {"/pmf.v1.PeopleManagement/GetTrackedPerson",
     &pmf::fuzz::Parses<pmf::v1::GetTrackedPersonRequest>},
    {"/pmf.v1.PeopleManagement/SetTrackRole", &pmf::fuzz::Parses<pmf::v1::SetTrackRoleRequest>},
    {"/pmf.v1.PeopleManagement/ResetTracker", &pmf::fuzz::Parses<pmf::v1::ResetTrackerRequest>},
    {"/pmf.v1.PeopleManagement/FindPeople", &pmf::fuzz::Parses<pmf::v1::FindPeopleRequest>},
    {"/pmf.v1.PeopleManagement/DescribePerson", &pmf::fuzz::Parses<pmf::v1::DescribePersonRequest>},
    {"/pmf.v1.PeopleManagement/LearnFace", &pmf::fuzz::Parses<pmf::v1::LearnFaceRequest>},
    {"/pmf.v1.PeopleManagement/ListFaces", &pmf::fuzz::Parses<pmf::v1::ListFacesRequest>},
    {"/pmf.v1.PeopleManagement/RenameFace", &pmf::fuzz::Parses<pmf::v1::RenameFaceRequest>},
    {"/pmf.v1.PeopleManagement/ForgetFace", &pmf::fuzz::Parses<pmf::v1::ForgetFaceRequest>},
    {"/pmf.v1.PeopleManagement/SetAutoLearn", &pmf::fuzz::Parses<pmf::v1::SetAutoLearnRequest>},
    {"/pmf.v1.PeopleManagement/GetFaceThumbnail",
     &pmf::fuzz::Parses<pmf::v1::GetFaceThumbnailRequest>},
    {"/pmf.v1.PeopleManagement/ListStreams", &pmf::fuzz::Parses<pmf::v1::ListStreamsRequest>},
};
constexpr std::size_t kRpcCount = std::size(kUnaryMethods) + 1;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const pmf::fuzz::FuzzCall call = pmf::fuzz::ParseFuzzCall(std::span(data, size));
  const auto channel = pmf::fuzz::FuzzServerChannel();
  const std::size_t rpc = call.rpc % kRpcCount;
  if (rpc < std::size(kUnaryMethods)) {
    pmf::fuzz::CallUnary(*channel, kUnaryMethods[rpc], call);
    return 0;
  }
  const auto stub = pmf::v1::PeopleManagement::NewStub(channel);
  pmf::fuzz::DriveBidiStream<pmf::v1::AnalyzeRequest, pmf::v1::AnalyzeResponse>(
      "StreamAnalyze", call,
      [&](grpc::ClientContext* context) { return stub->StreamAnalyze(context); });
  return 0;
}
