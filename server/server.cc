#include "server/server.h"

#include <chrono>
#include <system_error>
#include <utility>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "pmf/face_gallery/gallery_follower.h"
#include "pmf/face_gallery/gallery_store_factory.h"
#include "pmf/following/postgres_target_store.h"
#include "server/data_dir.h"
#include "server/listen_port.h"

namespace pmf::server {
namespace {

constexpr char kPeopleServiceName[] = "pmf.v1.PeopleManagement";
constexpr char kFollowingServiceName[] = "pmf.v1.PersonFollowing";
// A health service name of its own for the shared store (docs/fleet.md):
// while it is NOT_SERVING, Analyze still answers from memory and only writes
// fail, so the services' own names stay SERVING and a balancer keeps sending.
constexpr char kStoreServiceName[] = "pmf.store";

// Drops the reflection plugin from one builder: with a token required,
// reflection (which cannot check one) is not served at all.
class WithoutReflection final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    std::erase_if(*plugins,
                  [](const auto& plugin) { return plugin->name() == "proto_server_reflection"; });
  }
};

void PublishHealth(grpc::Server& server, bool pipeline_ok, bool following_ok) {
  grpc::HealthCheckServiceInterface* health = server.GetHealthCheckService();
  if (health == nullptr) return;
  health->SetServingStatus("", true);
  // A client that checks the service learns whether Analyze can work.
  health->SetServingStatus(kPeopleServiceName, pipeline_ok);
  // Following needs the pose stage (to find people) and the model store.
  health->SetServingStatus(kFollowingServiceName, following_ok);
}

// One synthetic frame before the port opens (Pipeline::WarmUp); a failure
// only costs the first request its speed, so it is logged, not fatal.
void WarmUpBeforeServing(pipeline::Pipeline& pipeline) {
  const auto start = std::chrono::steady_clock::now();
  if (const core::Status warmed = pipeline.WarmUp(); !warmed.ok()) {
    spdlog::warn("the warm-up frame failed (the first request will be slow): {}",
                 warmed.ToString());
    return;
  }
  spdlog::info(
      "pipeline warmed up in {:.0f} ms",
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

// The face gallery over the store the config names. Not fatal: the server
// serves without faces (their RPCs answer FAILED_PRECONDITION) and says why.
core::StatusOr<std::unique_ptr<face_gallery::Gallery>> OpenGallery(const ServerOptions& options) {
  face_gallery::GalleryConfig config = options.config.gallery;
  config.path = GalleryPath(options.data_dir, config);
  const std::string& url = options.config.store.url;
  const std::string where = url.empty() ? config.path.string() : "the shared store";
  auto store = face_gallery::OpenGalleryStore(url, config.path);
  core::StatusOr<std::unique_ptr<face_gallery::Gallery>> gallery =
      store.ok() ? face_gallery::Gallery::Open(config, *std::move(store)) : store.status();
  if (!gallery.ok()) {
    spdlog::error("face gallery in {} not opened, face RPCs will answer FAILED_PRECONDITION: {}",
                  where, gallery.status().ToString());
  } else if (!(*gallery)->loaded()) {
    spdlog::warn(
        "face gallery in {} not loaded yet (database unreachable); it loads when the "
        "database is back: {}",
        (*gallery)->store().Describe(), (*gallery)->Health().ToString());
  }
  return gallery;
}

// Target models in the data dir, or with the faces in the shared store.
core::StatusOr<std::unique_ptr<following::TargetStore>> OpenTargets(const ServerOptions& options) {
  if (!options.config.store.shared()) {
    return following::TargetStore::Open(TargetsDir(options.data_dir),
                                        options.config.following.model);
  }
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<following::PostgresTargetStore> store,
                       following::PostgresTargetStore::Open(options.config.store.url,
                                                            options.config.following.model));
  return std::unique_ptr<following::TargetStore>(std::move(store));
}

}  // namespace

core::StatusOr<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  PMF_RETURN_IF_ERROR(options.config.Validate());
  // Access first: a server that would be open by mistake does not start.
  PMF_ASSIGN_OR_RETURN(const std::string token_text, LoadToken(options.config.access));
  PMF_ASSIGN_OR_RETURN(const std::shared_ptr<grpc::ServerCredentials> credentials,
                       ServerCredentialsFor(options.config.access));
  const TokenCheck token(token_text);
  // Before the networks load: a port in use is said at once, not seconds later.
  PMF_RETURN_IF_ERROR(CheckListenPortFree(options.listen_address));
  PMF_RETURN_IF_ERROR(EnsurePrivateDir(options.data_dir));
  PMF_ASSIGN_OR_RETURN(DataDirLock data_dir_lock, DataDirLock::Acquire(options.data_dir));

  PMF_RETURN_IF_ERROR(ExportStorePassword(options.config.store));
  auto gallery = OpenGallery(options);
  face_gallery::Gallery* const followed =
      gallery.ok() && (*gallery)->store().shared() ? gallery->get() : nullptr;
  std::unique_ptr<face::FaceEmbedder> face_embedder;
  if (options.make_face_embedder) {
    auto made = options.make_face_embedder(options.config.pipeline.face.embedder);
    if (!made.ok()) return made.status();
    face_embedder = *std::move(made);
  }
  auto pipeline = pipeline::Pipeline::Create(
      options.config.pipeline, gallery.ok() ? gallery->get() : nullptr, std::move(face_embedder));
  const core::Status pipeline_status = pipeline.status();
  if (!pipeline_status.ok()) {
    spdlog::error("pose pipeline not loaded, Analyze will answer FAILED_PRECONDITION: {}",
                  pipeline_status.ToString());
  } else if (const core::Status faces = (*pipeline)->FaceStatus(); !faces.ok()) {
    spdlog::warn("face stage not loaded, Analyze leaves Person.face unset: {}", faces.ToString());
  }
  auto targets = OpenTargets(options);
  if (!targets.ok()) {
    spdlog::error(
        "target models not available, PersonFollowing will answer FAILED_PRECONDITION: {}",
        targets.status().ToString());
  } else {
    for (const std::string& file : (*targets)->skipped()) {
      spdlog::warn("target model file {} is damaged or has no model; skipped", file);
    }
  }
  if (pipeline.ok()) WarmUpBeforeServing(**pipeline);
  const bool following_ok = targets.ok() && pipeline_status.ok();
  // The people service owns the pipeline; following borrows it to find people.
  pipeline::Pipeline* shared_pipeline = pipeline.ok() ? pipeline->get() : nullptr;
  // One set of slots for every call that holds a decoded image, whichever
  // service it is on: they share the cores and the memory.
  auto admission = std::make_unique<AnalysisAdmission>(options.config);
  auto people = std::make_unique<PeopleService>(
      std::move(gallery), std::move(pipeline), options.config.image_limits, *admission,
      options.config.tracking, token, options.config.watch);
  auto following = std::make_unique<FollowingService>(
      std::move(targets), shared_pipeline, options.config.following, options.config.image_limits,
      *admission, token);
  std::unique_ptr<Server> server(new Server(std::move(admission), std::move(people),
                                            std::move(following), pipeline_status,
                                            std::move(data_dir_lock)));

  // Both are process-wide switches read when a server is built.
  grpc::EnableDefaultHealthCheckService(true);
  // Calling the init function also keeps the linker from dropping the plugin.
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  // gRPC's default (SO_REUSEPORT on Linux) lets a second server share the
  // port and take half of the calls; with it off, binding a port in use fails.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options.listen_address, credentials, &server->port_);
  if (token.required()) builder.SetOption(std::make_unique<WithoutReflection>());
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.config.max_message_bytes));
  builder.RegisterService(server->people_.get());
  builder.RegisterService(server->following_.get());
  server->grpc_server_ = builder.BuildAndStart();
  if (server->grpc_server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", options.listen_address,
                     " (in use by another process, or not an address of this machine)"));
  }
  server->keep_warm_ = std::make_unique<KeepWarm>(
      shared_pipeline, std::chrono::milliseconds(options.config.keep_warm_idle_ms));
  PublishHealth(*server->grpc_server_, pipeline_status.ok(), following_ok);
  if (followed != nullptr) server->FollowStore(*followed);
  return server;
}

Server::Server(std::unique_ptr<AnalysisAdmission> admission, std::unique_ptr<PeopleService> people,
               std::unique_ptr<FollowingService> following, core::Status pipeline_status,
               DataDirLock data_dir_lock)
    : data_dir_lock_(std::move(data_dir_lock)),
      admission_(std::move(admission)),
      people_(std::move(people)),
      following_(std::move(following)),
      pipeline_status_(std::move(pipeline_status)) {}

void Server::FollowStore(face_gallery::Gallery& gallery) {
  grpc::HealthCheckServiceInterface* health = grpc_server_->GetHealthCheckService();
  const std::string store = gallery.store().Describe();
  if (health != nullptr) health->SetServingStatus(kStoreServiceName, gallery.Health().ok());
  follower_ = std::make_unique<face_gallery::GalleryFollower>(
      gallery, [health, store](const core::Status& state) {
        if (health != nullptr) health->SetServingStatus(kStoreServiceName, state.ok());
        if (state.ok()) {
          spdlog::info("shared store {} reachable: face writes and other servers' changes flow",
                       store);
        } else {
          spdlog::warn(
              "shared store unreachable, Analyze answers from memory and face writes are "
              "UNAVAILABLE until it is back: {}",
              state.ToString());
        }
      });
}

Server::~Server() { Shutdown(std::chrono::milliseconds(0)); }

void Server::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_ || grpc_server_ == nullptr) return;
  shut_down_ = true;
  keep_warm_.reset();
  // Before the health service goes: the follower reports to it.
  follower_.reset();
  if (auto* health = grpc_server_->GetHealthCheckService()) health->Shutdown();
  // WatchStreams calls run until stopped: ended now, not after the grace.
  people_->StopWatchers();
  grpc_server_->Shutdown(std::chrono::system_clock::now() + grace);
  grpc_server_->Wait();
}

void Server::Wait() {
  if (grpc_server_ != nullptr) grpc_server_->Wait();
}

}  // namespace pmf::server
