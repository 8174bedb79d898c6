// What an AnalyzeRequest must hold before anything is decoded, and what it
// asks for beyond the pipeline's stages.
#pragma once

#include <cstdint>

#include "pmf/core/status.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// INVALID_ARGUMENT for an unknown feature, an over-long stream_id,
// FEATURE_TRACKING without a stream_id, a camera field of view outside
// [0, 180) degrees or a height outside [0, 10] m, or a timestamp outside
// google.protobuf.Timestamp's range.
core::Status ValidateAnalyzeRequest(const pmf::v1::AnalyzeRequest& request);

// `features` empty (everything) or naming FEATURE_TRACKING.
bool WantsTracking(const pmf::v1::AnalyzeRequest& request);

// [ms] Unix epoch: the request's timestamp, else the server's clock now.
std::int64_t FrameTimeMs(const pmf::v1::AnalyzeRequest& request);

}  // namespace pmf::server
