// Admission of the calls that hold a decoded image (Analyze, each frame of
// StreamAnalyze, LearnFace; PersonFollowing's Identify, each Follow frame and
// a whole CreateTargetModel): a slot among ServerConfig's
// max_concurrent_analyses (inflight_limit.h), and the time by which the
// analysis must be done. One instance per server (server.h), shared by both
// services.
#pragma once

#include <chrono>

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"
#include "server/inflight_limit.h"
#include "server/server_config.h"

namespace pmf::server {

class AnalysisAdmission {
 public:
  explicit AnalysisAdmission(const ServerConfig& config);

  // When an analysis must be done: the client's deadline or
  // limits.max_request_ms from the call's start, whichever comes first.
  struct Deadline {
    InflightLimit::Clock::time_point at;
    bool server_limit = false;  // limits.max_request_ms is the nearer one
  };
  Deadline DeadlineFor(const grpc::ServerContext& context,
                       InflightLimit::Clock::time_point call_start) const;

  InflightLimit& slots() { return slots_; }

  // RESOURCE_EXHAUSTED saying whether the queue was full or the wait ran out;
  // DEADLINE_EXCEEDED when the client's own deadline (`deadline`, not the
  // server's) ended the wait: the server is not what refused the call.
  core::Status Busy(const InflightLimit::Slot& slot, const Deadline& deadline) const;
  // `analysis_status`, except a DEADLINE_EXCEEDED that the server's limit
  // (not the client's deadline) caused: RESOURCE_EXHAUSTED naming the limit.
  core::Status Overran(const core::Status& analysis_status, const Deadline& deadline) const;

 private:
  InflightLimit slots_;
  int max_request_ms_;  // [ms] ServerConfig::max_request_ms
};

}  // namespace pmf::server
