// The running pmf gRPC server: PeopleManagement, PersonFollowing, health and
// reflection on one port. Used by pmf-server's main() and by in-process tests.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "pmf/core/status.h"
#include "pmf/face/face_embedder.h"
#include "pmf/face_gallery/gallery_follower.h"
#include "server/analysis_admission.h"
#include "server/data_dir.h"
#include "server/following_service.h"
#include "server/keep_warm.h"
#include "server/metrics_endpoint.h"
#include "server/people_service.h"
#include "server/server_config.h"
#include "server/server_metrics.h"

namespace pmf::server {

struct ServerOptions {
  // host:port; port 0 = any free port (read it back with Server::port()).
  std::string listen_address = "127.0.0.1:50051";
  // Where learned faces and models will be kept; created when missing.
  std::filesystem::path data_dir;
  ServerConfig config;
  // Builds the face stage's embedder; empty = dlib's ResNet from the
  // config's model files. Tests give a fake (tests/face/fake_face_embedder.h)
  // to serve the face RPCs without dlib's weights.
  std::function<core::StatusOr<std::unique_ptr<face::FaceEmbedder>>(
      const face::FaceEmbedderConfig&)>
      make_face_embedder;
};

class Server {
 public:
  // Validates the config, checks the port, creates the data dir, loads the
  // pipeline, runs it once on a synthetic frame (Pipeline::WarmUp) and starts
  // listening: health says SERVING only with a warm pipeline. A pipeline that fails to load does
  // not stop the server (see PeopleService); a bad config, data dir or address does.
  static core::StatusOr<std::unique_ptr<Server>> Start(const ServerOptions& options);
  ~Server();

  int port() const { return port_; }
  // The metrics endpoint's port (metrics.listen); 0 when it is off.
  int metrics_port() const { return metrics_endpoint_ ? metrics_endpoint_->port() : 0; }
  // OK when the pose pipeline loaded; otherwise why Analyze is refused.
  const core::Status& pipeline_status() const { return pipeline_status_; }

  // Health turns NOT_SERVING, new calls are refused, calls in flight get
  // until `grace` to finish and are then cancelled. Idempotent.
  void Shutdown(std::chrono::milliseconds grace);
  // Blocks until the server has shut down.
  void Wait();

 private:
  // Starts follower_ and the pmf.store health status.
  void FollowStore(face_gallery::Gallery& gallery);
  // The state metrics and, with metrics.listen, their endpoint.
  core::Status ServeMetrics(const MetricsConfig& config, const face_gallery::Gallery* gallery,
                            const pipeline::Pipeline* pipeline);
  Server(std::unique_ptr<AnalysisAdmission> admission, std::unique_ptr<PeopleService> people,
         std::unique_ptr<FollowingService> following, core::Status pipeline_status,
         DataDirLock data_dir_lock);

  // Held until the services (which keep its files open) are gone.
  DataDirLock data_dir_lock_;
  // The analysis slots and deadlines both services' image calls take; the
  // services point into it, hence declared before them.
  std::unique_ptr<AnalysisAdmission> admission_;
  // Services must outlive grpc_server_, hence declared first.
  std::unique_ptr<PeopleService> people_;
  std::unique_ptr<FollowingService> following_;
  core::Status pipeline_status_;
  std::unique_ptr<grpc::Server> grpc_server_;
  // Stopped before the services go (declared after them).
  std::unique_ptr<KeepWarm> keep_warm_;
  // A shared store's change follower (null for SQLite); it updates the
  // gallery the people service owns, so it is declared after the services.
  std::unique_ptr<face_gallery::GalleryFollower> follower_;
  // Read the services' state at each scrape: declared after them (gone first).
  std::unique_ptr<ServerStateMetrics> state_metrics_;
  std::unique_ptr<MetricsEndpoint> metrics_endpoint_;
  int port_ = 0;
  bool shut_down_ = false;
};

}  // namespace pmf::server
