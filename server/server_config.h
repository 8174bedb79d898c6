// The server's settings and the one place that reads its config file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/config/config_fields.h"
#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/following/following_config.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/stream/streams.h"
#include "server/access.h"
#include "server/store_config.h"
#include "server/watch_config.h"

namespace pmf::server {

using config::ConfigFieldVisitor;
using following::FollowingConfig;

inline constexpr std::int64_t kDefaultMaxMessageBytes = 32 << 20;  // [byte] 32 MiB

struct ServerConfig {
  // Requests above this are refused by gRPC itself with RESOURCE_EXHAUSTED.
  // 32 MiB holds a 4K RGB raw frame (25 MB) with room to spare.
  std::int64_t max_message_bytes = kDefaultMaxMessageBytes;  // [byte]
  // An encoded image cannot be larger than the message that carries it.
  core::ImageLimits image_limits{.max_encoded_bytes = kDefaultMaxMessageBytes};
  // Analyze calls holding a decoded image at once: the pose network runs as
  // many frames at once as the machine has cores (MoveNetConfig::instances),
  // so a few more keep it busy and more only cost memory.
  int max_concurrent_analyses = 4;
  // Calls that wait for one of those slots (a burst from several streams);
  // one more, or one that waited max_queue_wait_ms, is RESOURCE_EXHAUSTED.
  int max_queued_analyses = 16;
  int max_queue_wait_ms = 2000;  // [ms] also bounded by the client's deadline
  // [ms] the server's own deadline for an analysis (Analyze, one
  // StreamAnalyze frame), queue included; a client's shorter one wins. Past
  // it the call is RESOURCE_EXHAUSTED naming this limit. 10 s is ~300 frames'
  // work here: only a stuck or overloaded server gets near it. 0 = none.
  int max_request_ms = 10000;
  // [ms] idle time after which a synthetic frame keeps the pipeline warm
  // (server/keep_warm.h); 0 = never, the default: pmf-bench --serving found
  // no slowdown after 5, 30 or 70 s idle on this project's machine (0.94-1.08x
  // a warm Analyze), so the CPU it costs buys nothing there. The server warms
  // the pipeline once before it serves either way.
  int keep_warm_idle_ms = 0;
  pipeline::PipelineConfig pipeline;
  // The face gallery; an empty path = <data-dir>/faces.db.
  face_gallery::GalleryConfig gallery;
  // SQLite in the data dir, or a PostgreSQL database a fleet shares.
  StoreConfig store;
  // One people tracker per AnalyzeRequest.stream_id.
  stream::StreamsConfig tracking;
  // PersonFollowing: target models under <data-dir>/targets, identification
  // and the follow controller (modules/target_id, modules/follow defaults).
  FollowingConfig following;
  // TLS and the bearer token (access.h); relative paths are relative to the
  // config file.
  AccessConfig access;
  // ListStreams and WatchStreams for operators (watch_config.h); off by default.
  WatchConfig watch;
  // camera.calibration_profiles: name -> absolute file, as the file names
  // them; LoadServerConfig loads them into pipeline.profiles.
  std::map<std::string, std::filesystem::path> calibration_profile_files;

  // The config file's sections and the server's own keys in them; the
  // structs above name their keys themselves (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("limits.max_message_bytes", max_message_bytes);
    f.Section("limits", image_limits);
    f("limits.max_concurrent_analyses", max_concurrent_analyses);
    f("limits.max_queued_analyses", max_queued_analyses);
    f("limits.max_queue_wait_ms", max_queue_wait_ms);
    f("limits.max_request_ms", max_request_ms);
    f("pose.keep_warm_idle_ms", keep_warm_idle_ms);
    pipeline.VisitFields(f);
    f("camera.calibration_profiles", calibration_profile_files);
    f.Section("faces", gallery);
    f.Section("store", store);
    tracking.VisitFields(f);
    f.Section("following", following);
    f.Section("access", access);
    f.Section("watch", watch);
  }
  core::Status Validate() const;
};

// Parses the JSON text of a config file (keys: docs/configuration.md) over
// the defaults. INVALID_ARGUMENT on syntax errors, unknown keys, values of
// the wrong type or bad values; a bad value's message starts with its key and
// value ("posture.min_margin = -1: ..."). Relative file paths (calibration
// profiles, access) are resolved against `base_dir`; the profiles are loaded.
core::StatusOr<ServerConfig> ParseServerConfig(std::string_view json,
                                               const std::filesystem::path& base_dir = ".");

// Reads and parses a config file; NOT_FOUND when it cannot be read. Messages
// name the file.
core::StatusOr<ServerConfig> LoadServerConfig(const std::filesystem::path& path);

// The effective config as a config file: every key with its value, files as
// absolute paths, so that parsing the text gives the same config
// (pmf-server --print-config).
core::StatusOr<std::string> PrintServerConfig(const ServerConfig& config);

// Walks every key of `config` (ServerConfig::VisitFields) with `visitor`.
void VisitConfigFields(ConfigFieldVisitor& visitor, ServerConfig& config);

// Every key VisitConfigFields binds ("limits.max_pixels"), sorted; a key
// bound twice is listed twice.
std::vector<std::string> BoundConfigKeys();

}  // namespace pmf::server
