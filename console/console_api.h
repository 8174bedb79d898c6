// The console's HTTP side: the pages (embedded web/), the JSON API they call
// (docs/console.md lists it) and the token and same-origin checks in front
// of both. Each API call is one gRPC call to pmf-server with the console's
// own credentials, or a read of what StreamWatcher recorded.
#pragma once

#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include <httplib.h>

#include "access_guard.h"
#include "pmf/v1/following.grpc.pb.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "stream_watcher.h"
#include "watched_streams.h"

namespace pmf::console {

struct ConsoleApiOptions {
  std::string server;       // for error messages
  double timeout_s = 10.0;  // [s] deadline of each gRPC call
  // [bytes] largest request body: a rename's name is a few dozen bytes; a
  // larger body is refused with 413 before any handler reads it.
  std::size_t max_body_bytes = 16 * 1024;
};

class ConsoleApi {
 public:
  // `watcher` may be null (no watch thread: the live pages stay empty).
  ConsoleApi(std::shared_ptr<grpc::Channel> channel, ConsoleApiOptions options,
             const AccessGuard& guard, const WatchedStreams& streams, const StreamWatcher* watcher);

  // Installs the routes, the access checks and the error pages on `http`.
  void Register(httplib::Server& http);

 private:
  std::unique_ptr<grpc::ClientContext> Context(const std::string& stream_id = "") const;
  // `message` as JSON when the call succeeded, else the server's error.
  void Answer(httplib::Response& response, const grpc::Status& status,
              const google::protobuf::Message& message) const;
  void ConsoleStatus(httplib::Response& response) const;
  void Login(const httplib::Request& request, httplib::Response& response) const;
  void Streams(httplib::Response& response) const;
  void Frame(const std::string& stream_id, bool with_image, httplib::Response& response) const;
  void FrameJpeg(const std::string& stream_id, httplib::Response& response) const;
  void Tracks(const std::string& stream_id, httplib::Response& response) const;
  void Events(const std::string& stream_id, httplib::Response& response) const;
  void Faces(httplib::Response& response) const;
  void Thumbnail(const std::string& identity_id, httplib::Response& response) const;
  void Rename(const std::string& identity_id, const httplib::Request& request,
              httplib::Response& response) const;
  void Forget(const std::string& identity_id, httplib::Response& response) const;
  void Targets(httplib::Response& response) const;
  void Page(const httplib::Request& request, httplib::Response& response) const;

  std::unique_ptr<pmf::v1::PeopleManagement::Stub> people_;
  std::unique_ptr<pmf::v1::PersonFollowing::Stub> following_;
  ConsoleApiOptions options_;
  const AccessGuard& guard_;
  const WatchedStreams& streams_;
  const StreamWatcher* watcher_;
};

}  // namespace pmf::console
