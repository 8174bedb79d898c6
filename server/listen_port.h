// Whether the port a server is asked to listen on is free for it alone.
//
// gRPC turns on SO_REUSEPORT for its listeners on Linux by default, so a
// second server on a port already in use starts without an error and the
// kernel then spreads new connections over both: a robot's calls would reach
// two galleries in turn, and any local process could take half of them. The
// server turns that option off (GRPC_ARG_ALLOW_REUSEPORT = 0) and checks the
// port first with this, before it spends seconds loading and warming the
// networks, so a port in use stops start-up at once with a message saying so.
#pragma once

#include <string>
#include <string_view>

#include "pmf/core/host_port.h"
#include "pmf/core/status.h"

namespace pmf::server {

// The address parser every listen setting shares (pmf/core/host_port.h).
using core::HostPort;
using core::SplitListenAddress;

// `address` as pmf-server's --listen takes it: "host:port", "[v6]:port" or
// ":port" (every interface). OK when every address `host` resolves to can be
// bound at `port` without SO_REUSEPORT, and for port 0 (the kernel picks a
// free one) or a "unix:" address; UNAVAILABLE naming the address when one is
// in use or when `host` does not resolve to an address of this machine;
// INVALID_ARGUMENT for an address that is not host:port. `setting` is what
// the message tells the user to change.
core::Status CheckListenPortFree(std::string_view address, std::string_view setting = "--listen");

}  // namespace pmf::server
