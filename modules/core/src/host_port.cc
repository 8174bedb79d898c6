#include "pmf/core/host_port.h"

#include <charconv>

#include "absl/strings/str_cat.h"

namespace pmf::core {

StatusOr<HostPort> SplitListenAddress(std::string_view address_view) {
  const std::string address(address_view);
  HostPort parts;
  std::string rest;
  if (address.starts_with('[')) {
    const std::size_t close = address.find(']');
    if (close == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat("listen address ", address, ": no ']'"));
    }
    parts.host = address.substr(1, close - 1);
    rest = address.substr(close + 1);
  } else {
    const std::size_t colon = address.rfind(':');
    if (colon == std::string::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat("listen address ", address, " is not host:port"));
    }
    parts.host = address.substr(0, colon);
    rest = address.substr(colon);
  }
  int port = -1;
  const char* end = rest.data() + rest.size();
  if (!rest.starts_with(':') || std::from_chars(rest.data() + 1, end, port).ptr != end ||
      port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("listen address ", address, ": the port must be a number in [0, 65535]"));
  }
  parts.port = port;
  return parts;
}

}  // namespace pmf::core
