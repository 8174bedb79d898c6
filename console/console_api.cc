#include "console_api.h"

#include <algorithm>

#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include "client_rpc.h"
#include "json_reply.h"
#include "web_assets.h"

namespace pmf::console {
namespace {

// [chars] longest stream or identity id a path may carry: pmf's ids are
// UUIDs (36) and stream ids names a robot gives its cameras.
constexpr std::size_t kMaxIdChars = 256;

// The id of a route's first capture; false (and 400 sent) when unusable.
bool TakeId(const httplib::Request& request, httplib::Response& response, std::string& id) {
  id = request.matches.size() > 1 ? request.matches[1].str() : "";
  if (id.empty() || id.size() > kMaxIdChars) {
    ReplyError(response, 400, "an id of 1 to 256 characters is needed in the path");
    return false;
  }
  return true;
}

// Route patterns: an id is one path segment (the pages percent-encode it).
constexpr char kStreamRoute[] = R"(/api/streams/([^/]+)/)";
constexpr char kFaceRoute[] = R"(/api/faces/([^/]+)/)";

}  // namespace

ConsoleApi::ConsoleApi(std::shared_ptr<grpc::Channel> channel, ConsoleApiOptions options,
                       const AccessGuard& guard, const WatchedStreams& streams,
                       const StreamWatcher* watcher)
    : people_(pmf::v1::PeopleManagement::NewStub(channel)),
      following_(pmf::v1::PersonFollowing::NewStub(channel)),
      options_(std::move(options)),
      guard_(guard),
      streams_(streams),
      watcher_(watcher) {}

std::unique_ptr<grpc::ClientContext> ConsoleApi::Context(const std::string& stream_id) const {
  auto context = std::make_unique<grpc::ClientContext>();
  client::SetDeadline(*context, options_.timeout_s);
  client::RouteToStream(*context, stream_id);
  return context;
}

void ConsoleApi::Answer(httplib::Response& response, const grpc::Status& status,
                        const google::protobuf::Message& message) const {
  if (!status.ok()) return ReplyFailure(response, options_.server, status);
  ReplyMessage(response, message);
}

void ConsoleApi::Register(httplib::Server& http) {
  http.set_payload_max_length(options_.max_body_bytes);
  http.set_pre_routing_handler(
      [this](const httplib::Request& request, httplib::Response& response) {
        const std::optional<Refusal> refusal = guard_.Check(request);
        if (!refusal) return httplib::Server::HandlerResponse::Unhandled;
        const bool page = request.method == "GET" && request.path.rfind("/api/", 0) != 0;
        const std::optional<WebAsset> login = FindWebAsset("/login.html");
        if (page && refusal->http_status == 401 && login) {
          response.status = 401;
          response.set_content(std::string(login->body), std::string(login->content_type));
        } else {
          ReplyError(response, refusal->http_status, refusal->message);
        }
        return httplib::Server::HandlerResponse::Handled;
      });
  http.set_exception_handler(
      [](const httplib::Request& request, httplib::Response& response, std::exception_ptr) {
        spdlog::error("pmf-console: {} {} failed with an exception", request.method, request.path);
        ReplyError(response, 500, "the console failed on this request");
      });

  using Request = const httplib::Request&;
  using Response = httplib::Response&;
  http.Get("/api/status", [this](Request, Response r) { ConsoleStatus(r); });
  http.Post("/api/login", [this](Request q, Response r) { Login(q, r); });
  http.Get("/api/streams", [this](Request, Response r) { Streams(r); });
  const auto with_id = [](auto handle) {
    return [handle](Request q, Response r) {
      std::string id;
      if (TakeId(q, r, id)) handle(id, q, r);
    };
  };
  const std::string stream = kStreamRoute;
  http.Get(stream + "frame",
           with_id([this](auto& id, Request, Response r) { Frame(id, true, r); }));
  http.Get(stream + "people",
           with_id([this](auto& id, Request, Response r) { Frame(id, false, r); }));
  http.Get(stream + R"(frame\.jpg)",
           with_id([this](auto& id, Request, Response r) { FrameJpeg(id, r); }));
  http.Get(stream + "tracks", with_id([this](auto& id, Request, Response r) { Tracks(id, r); }));
  http.Get(stream + "events", with_id([this](auto& id, Request, Response r) { Events(id, r); }));
  http.Get("/api/faces", [this](Request, Response r) { Faces(r); });
  const std::string face = kFaceRoute;
  http.Get(face + R"(thumbnail\.jpg)",
           with_id([this](auto& id, Request, Response r) { Thumbnail(id, r); }));
  http.Post(face + "rename",
            with_id([this](auto& id, Request q, Response r) { Rename(id, q, r); }));
  http.Post(face + "forget", with_id([this](auto& id, Request, Response r) { Forget(id, r); }));
  http.Get("/api/targets", [this](Request, Response r) { Targets(r); });
  http.Get(R"(/api/.*)", [](Request, Response r) { ReplyError(r, 404, "no such API call"); });
  http.Get(R"(/[^/]*)", [this](Request q, Response r) { Page(q, r); });
}

void ConsoleApi::ConsoleStatus(httplib::Response& response) const {
  const WatchState state = watcher_ ? watcher_->State() : WatchState{};
  ReplyJson(response, "{\"server\": " + JsonString(options_.server) +
                          ", \"token\": " + (guard_.NeedsToken() ? "true" : "false") +
                          ", \"watching\": " + (state.watching ? "true" : "false") +
                          ", \"watch_error\": " + JsonString(state.error) + "}");
}

void ConsoleApi::Login(const httplib::Request& request, httplib::Response& response) const {
  if (!guard_.NeedsToken()) return ReplyJson(response, "{\"token\": false}");
  if (!guard_.Matches(request.get_param_value("token")) && !guard_.Matches(request.body)) {
    return ReplyError(response, 401, "wrong token");
  }
  response.set_header("Set-Cookie", guard_.LoginCookie());
  ReplyJson(response, "{\"token\": true}");
}

void ConsoleApi::Streams(httplib::Response& response) const {
  pmf::v1::ListStreamsResponse listed;
  const grpc::Status status =
      people_->ListStreams(Context().get(), pmf::v1::ListStreamsRequest(), &listed);
  // The server's list (tracks, frames), then streams only the watch has seen.
  std::string json = "{\"streams\": [";
  std::vector<std::string> seen;
  for (const pmf::v1::StreamSummary& summary : listed.streams()) {
    const auto latest = streams_.Latest(summary.stream_id());
    if (!seen.empty()) json += ", ";
    json += "{\"summary\": " + ToJson(summary) +
            ", \"frame_number\": " + std::to_string(latest ? latest->frame_number() : 0) + "}";
    seen.push_back(summary.stream_id());
  }
  for (const std::string& id : streams_.StreamIds()) {
    if (std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
    pmf::v1::StreamSummary summary;
    summary.set_stream_id(id);
    if (!seen.empty()) json += ", ";
    json += "{\"summary\": " + ToJson(summary) +
            ", \"frame_number\": " + std::to_string(streams_.Latest(id)->frame_number()) + "}";
    seen.push_back(id);
  }
  json += "], \"error\": " +
          JsonString(status.ok() ? "" : client::DescribeFailure(options_.server, status)) + "}";
  ReplyJson(response, json);
}

void ConsoleApi::Frame(const std::string& stream_id, bool with_image,
                       httplib::Response& response) const {
  const auto latest = streams_.Latest(stream_id);
  if (!latest) return ReplyError(response, 404, "no watched frame of stream " + stream_id);
  if (with_image) return ReplyMessage(response, *latest);
  pmf::v1::WatchedFrame people = *latest;
  people.clear_jpeg();
  ReplyMessage(response, people);
}

void ConsoleApi::FrameJpeg(const std::string& stream_id, httplib::Response& response) const {
  const auto latest = streams_.Latest(stream_id);
  if (!latest || latest->jpeg().empty()) {
    return ReplyError(response, 404, "no watched image of stream " + stream_id);
  }
  response.set_header("Cache-Control", "no-store");
  response.set_content(latest->jpeg(), "image/jpeg");
}

void ConsoleApi::Tracks(const std::string& stream_id, httplib::Response& response) const {
  pmf::v1::ListTrackedPeopleRequest request;
  request.set_stream_id(stream_id);
  pmf::v1::ListTrackedPeopleResponse tracks;
  const grpc::Status status =
      people_->ListTrackedPeople(Context(stream_id).get(), request, &tracks);
  if (!status.ok()) return ReplyFailure(response, options_.server, status);
  ReplyMessage(response, tracks);
}

void ConsoleApi::Events(const std::string& stream_id, httplib::Response& response) const {
  std::string json = "{\"events\": [";
  bool first = true;
  for (const pmf::v1::SocialEvent& event : streams_.Timeline(stream_id)) {
    json += (first ? "" : ", ") + ToJson(event);
    first = false;
  }
  ReplyJson(response, json + "]}");
}

void ConsoleApi::Faces(httplib::Response& response) const {
  pmf::v1::ListFacesResponse faces;
  Answer(response, people_->ListFaces(Context().get(), pmf::v1::ListFacesRequest(), &faces), faces);
}

void ConsoleApi::Thumbnail(const std::string& identity_id, httplib::Response& response) const {
  pmf::v1::GetFaceThumbnailRequest request;
  request.set_identity_id(identity_id);
  pmf::v1::FaceThumbnail thumbnail;
  const grpc::Status status = people_->GetFaceThumbnail(Context().get(), request, &thumbnail);
  if (!status.ok()) return ReplyFailure(response, options_.server, status);
  response.set_header("Cache-Control", "no-store");
  response.set_content(thumbnail.jpeg(), "image/jpeg");
}

void ConsoleApi::Rename(const std::string& identity_id, const httplib::Request& request,
                        httplib::Response& response) const {
  pmf::v1::RenameFaceRequest rename;
  if (!google::protobuf::util::JsonStringToMessage(request.body, &rename).ok()) {
    return ReplyError(response, 400, "the body must be JSON: {\"name\": \"...\"}");
  }
  rename.set_identity_id(identity_id);
  pmf::v1::FaceIdentity renamed;
  const grpc::Status status = people_->RenameFace(Context().get(), rename, &renamed);
  if (status.ok())
    spdlog::info("pmf-console: renamed face {} to '{}'", identity_id, renamed.name());
  Answer(response, status, renamed);
}

void ConsoleApi::Forget(const std::string& identity_id, httplib::Response& response) const {
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id(identity_id);
  pmf::v1::ForgetFaceResponse forgotten;
  const grpc::Status status = people_->ForgetFace(Context().get(), forget, &forgotten);
  if (status.ok()) spdlog::info("pmf-console: forgot face {}", identity_id);
  Answer(response, status, forgotten);
}

void ConsoleApi::Targets(httplib::Response& response) const {
  pmf::v1::ListTargetModelsResponse models;
  Answer(response,
         following_->ListTargetModels(Context().get(), pmf::v1::ListTargetModelsRequest(), &models),
         models);
}

void ConsoleApi::Page(const httplib::Request& request, httplib::Response& response) const {
  const std::optional<WebAsset> asset = FindWebAsset(request.path);
  if (!asset) return ReplyError(response, 404, "no page " + request.path);
  response.set_content(std::string(asset->body), std::string(asset->content_type));
}

}  // namespace pmf::console
