// CheckListenPortFree: a port some other socket listens on is refused with a
// message naming it; free ports, port 0 and malformed addresses as documented.
#include "server/listen_port.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

namespace pmf::server {
namespace {

// A listening TCP socket on 127.0.0.1 at a port the kernel picks, made as a
// gRPC server makes its own (SO_REUSEADDR and SO_REUSEPORT on).
class Listener {
 public:
  Listener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int on = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &on, sizeof(on));
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof(address);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), length) != 0 ||
        ::listen(fd_, 4) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      ADD_FAILURE() << "cannot make a listening socket";
    }
    port_ = ntohs(address.sin_port);
  }
  ~Listener() { ::close(fd_); }
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(ListenPortTest, APortSomeoneListensOnIsInUse) {
  const Listener other;
  const std::string address = "127.0.0.1:" + std::to_string(other.port());
  const core::Status status = CheckListenPortFree(address);
  EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(status.message().find(address + " is already in use"), std::string::npos)
      << status.message();
}

TEST(ListenPortTest, AllInterfacesIncludeTheLoopbackPortInUse) {
  const Listener other;
  EXPECT_EQ(CheckListenPortFree("0.0.0.0:" + std::to_string(other.port())).code(),
            absl::StatusCode::kUnavailable);
}

TEST(ListenPortTest, APortNobodyUsesIsFree) {
  int port = 0;
  {
    const Listener closed_again;
    port = closed_again.port();
  }
  EXPECT_TRUE(CheckListenPortFree("127.0.0.1:" + std::to_string(port)).ok());
  EXPECT_TRUE(CheckListenPortFree("localhost:" + std::to_string(port)).ok());
}

TEST(ListenPortTest, PortZeroAndUnixSocketsAreNotChecked) {
  EXPECT_TRUE(CheckListenPortFree("127.0.0.1:0").ok());
  EXPECT_TRUE(CheckListenPortFree("unix:/tmp/pmf.sock").ok());
}

TEST(ListenPortTest, MalformedAddressesAreInvalidArguments) {
  for (const char* address : {"127.0.0.1", "127.0.0.1:", "127.0.0.1:http", "127.0.0.1:65536",
                              "[::1:50051"}) {
    EXPECT_EQ(CheckListenPortFree(address).code(), absl::StatusCode::kInvalidArgument) << address;
  }
  EXPECT_EQ(CheckListenPortFree("no-such-host.invalid:50051").code(),
            absl::StatusCode::kUnavailable);
  EXPECT_EQ(CheckListenPortFree("256.1.1.1:1").code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace pmf::server
