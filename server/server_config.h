// The server's settings and the one place that reads its config file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>

#include "pmf/core/image.h"
#include "pmf/core/status.h"
#include "pmf/pipeline/pipeline.h"
#include "server/follow_session.h"
#include "server/stream_trackers.h"

namespace pmf::server {

inline constexpr std::int64_t kDefaultMaxMessageBytes = 32 << 20;  // [byte] 32 MiB

struct ServerConfig {
  // Requests above this are refused by gRPC itself with RESOURCE_EXHAUSTED.
  // 32 MiB holds a 4K RGB raw frame (25 MB) with room to spare.
  std::int64_t max_message_bytes = kDefaultMaxMessageBytes;  // [byte]
  // An encoded image cannot be larger than the message that carries it.
  core::ImageLimits image_limits{.max_encoded_bytes = kDefaultMaxMessageBytes};
  // Analyze calls holding a decoded image at once; the network runs one at a
  // time, so a few queued frames keep it busy and more only cost memory.
  int max_concurrent_analyses = 4;
  pipeline::PipelineConfig pipeline;
  // The face gallery; an empty path = <data-dir>/faces.db.
  identity::GalleryConfig gallery;
  // One people tracker per AnalyzeRequest.stream_id.
  StreamTrackersConfig tracking;
  // PersonFollowing: target models under <data-dir>/targets, identification
  // and the follow controller (modules/identify, modules/follow defaults).
  FollowingConfig following;

  core::Status Validate() const;
};

// Parses the JSON text of a config file (see server/config.proto) over the
// defaults. INVALID_ARGUMENT on syntax errors, unknown keys or bad values.
// Relative calibration profile paths are resolved against `base_dir`.
core::StatusOr<ServerConfig> ParseServerConfig(std::string_view json,
                                               const std::filesystem::path& base_dir = ".");

// Reads and parses a config file; NOT_FOUND when it cannot be read. Messages
// name the file.
core::StatusOr<ServerConfig> LoadServerConfig(const std::filesystem::path& path);

}  // namespace pmf::server
