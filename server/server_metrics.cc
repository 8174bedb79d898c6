#include "server/server_metrics.h"

#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/stream/streams.h"
#include "pmf/v1/people_service.pb.h"
#include "server/inflight_limit.h"

namespace pmf::server {
namespace {

using metrics::Family;
using metrics::Histogram;
using metrics::MetricType;
using metrics::Sample;

// [s] Call durations: a cached query takes ~0.1 ms, an Analyze of a 640x480
// frame 25-40 ms here (docs/speed.md), LearnFace a few hundred ms, and a
// StreamAnalyze lasts as long as its camera runs (hence up to 5 min; longer
// ones land in +Inf).
const std::vector<double> kCallBounds = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25,
                                         0.5,    1,     2.5,    5,     10,   30,    60,   300};
// [s] Stage durations: fine between 5 and 50 ms, where the pose passes
// (~10 ms), the far-people tiles (~12 ms) and the face stage lie
// (docs/speed.md), so histogram_quantile's p50 / p95 interpolate within a
// few ms; tracking and decoding take well under a millisecond.
const std::vector<double> kStageBounds = {0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
                                          0.0075, 0.01,    0.015,  0.02,  0.03,   0.05,
                                          0.075,  0.1,     0.25,   0.5,   1};
// [s] Slot waits: le="0" counts the calls that found a slot free at once;
// limits.max_queue_wait_ms (2 s by default) ends every wait.
const std::vector<double> kQueueBounds = {0,   0.001, 0.005, 0.01, 0.025, 0.05,
                                          0.1, 0.25,  0.5,   1,    2,     5};

// grpc::StatusCode's canonical names: the codes absl::StatusCode numbers
// alike; a code outside them is counted as UNKNOWN.
std::string CodeName(grpc::StatusCode code) {
  const std::string name = absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
  return name.empty() ? "UNKNOWN" : name;
}

double Seconds(std::chrono::steady_clock::duration took) {
  return std::chrono::duration<double>(took).count();
}

// The event families, registered once with the registry.
struct EventMetrics {
  explicit EventMetrics(metrics::Registry& registry)
      : calls(registry.AddCounter("pmf_rpc_calls_total",
                                  "Finished RPCs by service, method and gRPC status code "
                                  "(refused ones included).",
                                  {"service", "method", "code"})),
        call_seconds(registry.AddHistogram(
            "pmf_rpc_duration_seconds",
            "Time from a call's arrival to its answer on the server, by service and method "
            "(a StreamAnalyze call: the whole stream).",
            {"service", "method"}, kCallBounds)),
        stage_seconds(registry.AddHistogram(
            "pmf_stage_duration_seconds",
            "Time of one stage of an analysed frame (AnalyzeResponse.timings), by stage.",
            {"stage"}, kStageBounds)),
        queue_wait_seconds(
            registry
                .AddHistogram("pmf_analysis_queue_wait_seconds",
                              "Time a call holding an image waited for an analysis slot "
                              "(limits.max_concurrent_analyses); 0 when one was free.",
                              {}, kQueueBounds)
                .With({})) {
    registry.AddGauge("pmf_build_info", "Always 1; the label is pmf's version.", {"version"})
        .With({PMF_VERSION})
        .Set(1);
    registry
        .AddGauge("pmf_start_time_seconds",
                  "Unix time when this process' first server had loaded its models and "
                  "made its metrics.")
        .With({})
        .Set(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
                 .count());
  }

  Family<metrics::Counter>& calls;
  Family<Histogram>& call_seconds;
  Family<Histogram>& stage_seconds;
  Histogram& queue_wait_seconds;
};

EventMetrics& Events() {
  static EventMetrics* const events = new EventMetrics(MetricsRegistry());
  return *events;
}

std::vector<Sample> One(double value) { return {Sample{{}, value}}; }

// Counts of a family with one label: (label value, count) each.
std::vector<Sample> ByLabel(std::initializer_list<std::pair<const char*, std::uint64_t>> counts) {
  std::vector<Sample> samples;
  for (const auto& [label, count] : counts) {
    samples.push_back({{label}, static_cast<double>(count)});
  }
  return samples;
}

// One sample per model the pipeline loaded, made by `sample(load)`.
template <class MakeSample>
std::vector<Sample> PerModel(const pipeline::Pipeline& pipeline, MakeSample sample) {
  std::vector<Sample> samples;
  for (const pipeline::Pipeline::ModelLoad& load : pipeline.model_loads()) {
    samples.push_back(sample(load));
  }
  return samples;
}

}  // namespace

metrics::Registry& MetricsRegistry() {
  // Never destroyed: a call finishing during exit still has its counters.
  static metrics::Registry* const registry = new metrics::Registry();
  return *registry;
}

void RecordRpc(std::string_view rpc, grpc::StatusCode code,
               std::chrono::steady_clock::duration took) {
  const std::size_t slash = rpc.rfind('/');
  const std::string_view service = slash == std::string_view::npos ? "" : rpc.substr(0, slash);
  const std::string_view method = slash == std::string_view::npos ? rpc : rpc.substr(slash + 1);
  EventMetrics& events = Events();
  events.calls.With({service, method, CodeName(code)}).Increment();
  events.call_seconds.With({service, method}).Observe(Seconds(took));
}

void RecordStageTimings(const pmf::v1::AnalyzeResponse& response) {
  Family<Histogram>& stages = Events().stage_seconds;
  for (const pmf::v1::StageTiming& timing : response.timings()) {
    if (timing.stage() == "queue") continue;
    stages.With({timing.stage()}).Observe(timing.milliseconds() / 1000.0);
  }
}

Histogram& QueueWaitHistogram() { return Events().queue_wait_seconds; }

ServerStateMetrics::ServerStateMetrics(const Sources& sources) {
  metrics::Registry& registry = MetricsRegistry();
  // The event families first, so a scrape before the first call shows them.
  Events();
  auto add = [&](std::string name, std::string help, MetricType type,
                 std::vector<std::string> labels, metrics::Registry::Collect collect) {
    registrations_.push_back(registry.AddCallback(std::move(name), std::move(help), type,
                                                  std::move(labels), std::move(collect)));
  };
  if (const stream::Streams* streams = sources.streams) {
    add("pmf_streams", "Tracked camera streams (AnalyzeRequest.stream_id) held now.",
        MetricType::kGauge, {}, [streams] { return One(streams->size()); });
    add("pmf_tracks", "Live tracks over every stream.", MetricType::kGauge, {},
        [streams] { return One(streams->TrackCount()); });
  }
  if (const InflightLimit* slots = sources.slots) {
    add("pmf_analyses_in_flight", "Calls holding an analysis slot now.", MetricType::kGauge, {},
        [slots] { return One(slots->inflight()); });
    add("pmf_analysis_queue_depth", "Calls waiting for an analysis slot now.", MetricType::kGauge,
        {}, [slots] { return One(slots->waiting()); });
  }
  if (const face_gallery::Gallery* gallery = sources.gallery) {
    add("pmf_gallery_identities", "Identities in the face gallery.", MetricType::kGauge, {},
        [gallery] { return One(static_cast<double>(gallery->size())); });
    add("pmf_gallery_embeddings", "Face embeddings stored over every identity.", MetricType::kGauge,
        {}, [gallery] { return One(static_cast<double>(gallery->embedding_count())); });
    add("pmf_faces_learned_total",
        "Faces this server taught its gallery: source=learn_face (LearnFace, new or known "
        "identity), source=auto (a stranger auto-learned as a new identity).",
        MetricType::kCounter, {"source"}, [gallery] {
          const face_gallery::Gallery::Activity activity = gallery->activity();
          return ByLabel({{"auto", activity.auto_learned}, {"learn_face", activity.learned}});
        });
    add("pmf_faces_forgotten_total",
        "Identities this server removed: reason=forget_face (ForgetFace), reason=evicted (the "
        "stranger seen longest ago, to make room at faces.max_identities).",
        MetricType::kCounter, {"reason"}, [gallery] {
          const face_gallery::Gallery::Activity activity = gallery->activity();
          return ByLabel({{"evicted", activity.evicted}, {"forget_face", activity.forgotten}});
        });
  }
  if (const pipeline::Pipeline* pipeline = sources.pipeline) {
    add("pmf_model_load_seconds", "Time each model took to load at start, by model.",
        MetricType::kGauge, {"model"}, [pipeline] {
          return PerModel(*pipeline, [](const auto& load) {
            return Sample{{load.model}, load.seconds};
          });
        });
    add("pmf_model_info", "Always 1; the labels name each loaded model and its version.",
        MetricType::kGauge, {"model", "version"}, [pipeline] {
          return PerModel(*pipeline, [](const auto& load) {
            return Sample{{load.model, load.version}, 1};
          });
        });
  }
}

}  // namespace pmf::server
