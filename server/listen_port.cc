#include "server/listen_port.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

// errno of binding one address as gRPC would, less SO_REUSEPORT; 0 if free.
int TryBind(const addrinfo& candidate) {
  const int fd =
      ::socket(candidate.ai_family, candidate.ai_socktype | SOCK_CLOEXEC, candidate.ai_protocol);
  if (fd < 0) return errno;
  // As gRPC's listener: a port whose last connection is in TIME_WAIT is free.
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
  if (candidate.ai_family == AF_INET6) ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &on, sizeof(on));
  const int result = ::bind(fd, candidate.ai_addr, candidate.ai_addrlen) == 0 ? 0 : errno;
  ::close(fd);
  return result;
}

}  // namespace

core::Status CheckListenPortFree(std::string_view address_view, std::string_view setting) {
  // Debian's Abseil has its own string_view, which StrCat wants.
  const std::string address(address_view);
  if (address.starts_with("unix:")) return absl::OkStatus();
  PMF_ASSIGN_OR_RETURN(const HostPort parts, SplitListenAddress(address));
  if (parts.port == 0) return absl::OkStatus();
  const std::string port = std::to_string(parts.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const int resolved = ::getaddrinfo(parts.host.empty() ? nullptr : parts.host.c_str(),
                                     port.c_str(), &hints, &found);
  if (resolved != 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", address, ": ", ::gai_strerror(resolved)));
  }
  core::Status status = absl::OkStatus();
  for (const addrinfo* candidate = found; candidate != nullptr && status.ok();
       candidate = candidate->ai_next) {
    const int error = TryBind(*candidate);
    if (error == EADDRINUSE) {
      status = absl::UnavailableError(
          absl::StrCat(address,
                       " is already in use by another process (another pmf-server? `ss -ltnp "
                       "'sport = :",
                       port, "'` shows which); stop it or pass another ", std::string(setting)));
    } else if (error == EAFNOSUPPORT) {
      continue;  // e.g. no IPv6 on this machine: gRPC skips it too
    } else if (error != 0) {
      status = absl::UnavailableError(
          absl::StrCat("cannot listen on ", address, ": ", std::strerror(error)));
    }
  }
  ::freeaddrinfo(found);
  return status;
}

}  // namespace pmf::server
