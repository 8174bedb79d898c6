// A listen address as pmf's programs take it (pmf-server --listen,
// metrics.listen, pmf-console --listen): "host:port", "[v6]:port" or ":port".
#pragma once

#include <string>
#include <string_view>

#include "pmf/core/status.h"

namespace pmf::core {

struct HostPort {
  std::string host;  // empty: every interface; an IPv6 address without its []
  int port = 0;
};

// "host:port", "[v6]:port" or ":port" split; INVALID_ARGUMENT for an address
// that is not host:port or a port outside [0, 65535].
StatusOr<HostPort> SplitListenAddress(std::string_view address);

}  // namespace pmf::core
