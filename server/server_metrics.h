// What pmf-server measures for Prometheus (docs/metrics.md lists every
// metric with its unit). Events (calls, stage and queue times) go into one
// process-wide registry as they happen, from the few places every call
// passes: GuardRpc (access.h) for calls, AnalysisRpcs for a frame's stages,
// InflightLimit for slot waits. State (streams, tracks, gallery size, slots
// in use, model load times) is read from a running server at scrape time
// (ServerStateMetrics). Each server's endpoint renders the process' registry;
// two servers in one process (tests) add up.
#pragma once

#include <chrono>
#include <string_view>
#include <vector>

#include <grpcpp/support/status.h>

#include "pmf/metrics/registry.h"

// Declared only: access.h, which every service includes, includes this.
namespace pmf::v1 {
class AnalyzeResponse;
}
namespace pmf::face_gallery {
class Gallery;
}
namespace pmf::pipeline {
class Pipeline;
}
namespace pmf::stream {
class Streams;
}

namespace pmf::server {

class InflightLimit;

// Every pmf-server metric is registered here (made on first use).
metrics::Registry& MetricsRegistry();

// One finished call of `rpc` ("pmf.v1.PeopleManagement/Analyze"), refused
// ones included: pmf_rpc_calls_total{service,method,code} and
// pmf_rpc_duration_seconds{service,method}.
void RecordRpc(std::string_view rpc, grpc::StatusCode code,
               std::chrono::steady_clock::duration took);

// An analysed frame's AnalyzeResponse.timings into
// pmf_stage_duration_seconds{stage}; "queue" is left out, as
// pmf_analysis_queue_wait_seconds has every wait (not only those > 0).
void RecordStageTimings(const pmf::v1::AnalyzeResponse& response);

// pmf_analysis_queue_wait_seconds, for InflightLimit's waits.
metrics::Histogram& QueueWaitHistogram();

// A running server's state as gauges and counters read at each scrape; they
// leave the registry with this object. Every pointer may be null (that part
// did not load) and must outlive this.
class ServerStateMetrics {
 public:
  struct Sources {
    const stream::Streams* streams = nullptr;
    const face_gallery::Gallery* gallery = nullptr;
    const InflightLimit* slots = nullptr;
    const pipeline::Pipeline* pipeline = nullptr;
  };
  explicit ServerStateMetrics(const Sources& sources);

 private:
  std::vector<metrics::CallbackRegistration> registrations_;
};

}  // namespace pmf::server
