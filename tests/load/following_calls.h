// The load test's PersonFollowing calls: the inputs, made once and shared
// read-only by the clients, and one call of each kind with the statuses it
// may get. Images are small (320x240 per person) so that a call costs about
// what the test's Analyze of a 320x240 photo costs and the run stays short.
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"
#include "pmf/v1/following.grpc.pb.h"

namespace pmf::server::testing {

struct FollowingInputs {
  std::vector<pmf::v1::TargetFrame> turn;  // one CreateTargetModel stream
  std::string model_id;                    // the model created from `turn` at the start
  pmf::v1::IdentifyRequest identify;       // two people side by side, the target on the left
  pmf::v1::FollowFrame follow;             // a real photo (three people), flat depth
};

// The turn and the requests; `photo_jpeg` is the test's 320x240 photo.
// NOT_FOUND naming scripts/setup when a photo is missing.
core::StatusOr<FollowingInputs> MakeFollowingInputs(const std::string& photo_jpeg);

// Creates the model of `inputs.turn`; its id, or why not.
core::StatusOr<std::string> CreateModel(pmf::v1::PersonFollowing::Stub& stub,
                                        const FollowingInputs& inputs);

// How many models the server keeps; -1 when ListTargetModels fails.
int CountModels(pmf::v1::PersonFollowing::Stub& stub);

// The PersonFollowing calls of the mix, valid and hostile.
enum class FollowingKind {
  kIdentify,                   // two candidates: OK
  kIdentifyTinyDeadline,       // 2 ms client deadline: OK or DEADLINE_EXCEEDED
  kIdentifyTooManyCandidates,  // over following.max_identify_candidates: RESOURCE_EXHAUSTED
  kIdentifyUnknownModel,       // NOT_FOUND
  kIdentifyBadDepthSize,       // depth of another size than the image: INVALID_ARGUMENT
  kFollow,                     // two frames, then WritesDone: OK
  kFollowAbandoned,            // one frame answered, then gone: CANCELLED
  kFollowUnknownModel,         // NOT_FOUND
  kCreateAndDelete,            // CreateTargetModel of the turn, then DeleteTargetModel: OK
  kCreateBadDepthSize,         // its first frame's depth of another size: INVALID_ARGUMENT
  kCreateAbandoned,            // half the turn, then gone: CANCELLED, and no model kept
};

// One call's outcome: what it was, the status it got, the ones it may get.
struct FollowingOutcome {
  std::string kind;
  grpc::Status status;
  std::set<grpc::StatusCode> expected;
};

// Makes one call of `kind`; `sequence` numbers the client's calls (Follow's
// timestamps increase with it).
FollowingOutcome FollowingCall(pmf::v1::PersonFollowing::Stub& stub, const FollowingInputs& inputs,
                               FollowingKind kind, int sequence);

}  // namespace pmf::server::testing
