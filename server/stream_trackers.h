// The name the config code (server_config.h, config_fields.cc) still uses
// for the streams' settings; the streams themselves live in modules/stream.
#pragma once

#include "pmf/stream/streams.h"

namespace pmf::server {

using StreamTrackersConfig = stream::StreamsConfig;

}  // namespace pmf::server
