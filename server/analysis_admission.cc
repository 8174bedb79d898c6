#include "server/analysis_admission.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "server/server_metrics.h"

namespace pmf::server {
namespace {

// The client's deadline on the steady clock (far away when it set none).
InflightLimit::Clock::time_point SteadyDeadline(const grpc::ServerContext& context) {
  const auto left = context.deadline() - std::chrono::system_clock::now();
  const auto capped = std::min<std::chrono::system_clock::duration>(left, std::chrono::hours(1));
  return InflightLimit::Clock::now() +
         std::chrono::duration_cast<InflightLimit::Clock::duration>(capped);
}

}  // namespace

AnalysisAdmission::AnalysisAdmission(const ServerConfig& config)
    : slots_(config.max_concurrent_analyses, config.max_queued_analyses,
             std::chrono::milliseconds(config.max_queue_wait_ms), &QueueWaitHistogram()),
      max_request_ms_(config.max_request_ms) {}

AnalysisAdmission::Deadline AnalysisAdmission::DeadlineFor(
    const grpc::ServerContext& context, InflightLimit::Clock::time_point call_start) const {
  const auto client = SteadyDeadline(context);
  if (max_request_ms_ <= 0) return {client, false};
  const auto server = call_start + std::chrono::milliseconds(max_request_ms_);
  return server < client ? Deadline{server, true} : Deadline{client, false};
}

core::Status AnalysisAdmission::Busy(const InflightLimit::Slot& slot,
                                     const Deadline& deadline) const {
  if (!deadline.server_limit && InflightLimit::Clock::now() >= deadline.at) {
    return absl::DeadlineExceededError(
        absl::StrCat("the client's deadline passed after ", static_cast<int>(slot.waited_ms()),
                     " ms waiting for one of ", slots_.max_inflight(), " analysis slots"));
  }
  return absl::ResourceExhaustedError(
      slot.waited_ms() > 0
          ? absl::StrCat("server busy: waited ", static_cast<int>(slot.waited_ms()),
                         " ms for one of ", slots_.max_inflight(),
                         " analysis slots; retry shortly or send fewer frames")
          : absl::StrCat("server busy: ", slots_.max_inflight(), " analyses running and ",
                         slots_.max_waiting(), " waiting; retry shortly"));
}

core::Status AnalysisAdmission::Overran(const core::Status& analysis_status,
                                        const Deadline& deadline) const {
  if (!deadline.server_limit || !absl::IsDeadlineExceeded(analysis_status)) {
    return analysis_status;
  }
  return absl::ResourceExhaustedError(absl::StrCat(analysis_status.message(),
                                                   ": the call took longer than ", max_request_ms_,
                                                   " ms (limits.max_request_ms)"));
}

}  // namespace pmf::server
