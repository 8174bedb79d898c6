#include "server/people_service.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "pmf/core/uuid.h"
#include "server/person_queries.h"
#include "server/proto_convert.h"
#include "server/status_mapping.h"
#include "server/track_convert.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

std::string RpcName(std::string_view method) {
  return std::string("pmf.v1.PeopleManagement/").append(method);
}

core::Status ValidateFeatures(const google::protobuf::RepeatedField<int>& features) {
  for (int i = 0; i < features.size(); ++i) {
    const int value = features.Get(i);
    if (value == pmf::v1::FEATURE_UNSPECIFIED || !pmf::v1::Feature_IsValid(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("features[", i, "] = ", value,
                       " is not a known Feature; leave `features` empty to compute everything"));
    }
  }
  return absl::OkStatus();
}

core::Status ValidateCamera(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_camera()) return absl::OkStatus();
  const double fov = request.camera().horizontal_fov_deg();
  // 0 = server default; a pinhole camera sees strictly less than 180 degrees.
  if (!std::isfinite(fov) || fov < 0.0 || fov >= 180.0) {
    return absl::InvalidArgumentError(absl::StrCat("camera.horizontal_fov_deg = ", fov,
                                                   " must be in [0, 180) degrees (0 = default)"));
  }
  const double height = request.camera().height_m();
  if (!std::isfinite(height) || height < 0.0 || height > 10.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.height_m = ", height, " must be in [0, 10] metres (0 = default)"));
  }
  return absl::OkStatus();
}

core::Status ValidateTimestamp(const pmf::v1::AnalyzeRequest& request) {
  if (!request.has_timestamp()) return absl::OkStatus();
  const auto& t = request.timestamp();
  if (t.seconds() < TimeUtil::kTimestampMinSeconds ||
      t.seconds() > TimeUtil::kTimestampMaxSeconds || t.nanos() < 0 || t.nanos() > 999'999'999) {
    return absl::InvalidArgumentError(
        "timestamp is outside the range google.protobuf.Timestamp allows");
  }
  return absl::OkStatus();
}

bool WantsTracking(const pmf::v1::AnalyzeRequest& request) {
  if (request.features().empty()) return true;
  for (const int feature : request.features()) {
    if (feature == pmf::v1::FEATURE_TRACKING) return true;
  }
  return false;
}

core::Status ValidateRequest(const pmf::v1::AnalyzeRequest& request) {
  PMF_RETURN_IF_ERROR(ValidateFeatures(request.features()));
  PMF_RETURN_IF_ERROR(ValidateStreamIdLength(request.stream_id()));
  if (!request.features().empty() && WantsTracking(request) && request.stream_id().empty()) {
    return absl::InvalidArgumentError(
        "FEATURE_TRACKING needs a stream_id: tracks belong to one camera stream");
  }
  PMF_RETURN_IF_ERROR(ValidateCamera(request));
  return ValidateTimestamp(request);
}

// The client's deadline on the steady clock (far away when it set none).
InflightLimit::Clock::time_point SteadyDeadline(const grpc::ServerContext& context) {
  const auto left = context.deadline() - std::chrono::system_clock::now();
  const auto capped = std::min<std::chrono::system_clock::duration>(left, std::chrono::hours(1));
  return InflightLimit::Clock::now() +
         std::chrono::duration_cast<InflightLimit::Clock::duration>(capped);
}

// When an analysis must be done: the client's deadline or the server's
// limits.max_request_ms from the call's start, whichever comes first.
struct AnalysisDeadline {
  InflightLimit::Clock::time_point at;
  bool server_limit = false;  // limits.max_request_ms is the nearer one
};

AnalysisDeadline DeadlineFor(const grpc::ServerContext& context,
                             InflightLimit::Clock::time_point call_start, int max_request_ms) {
  const auto client = SteadyDeadline(context);
  if (max_request_ms <= 0) return {client, false};
  const auto server = call_start + std::chrono::milliseconds(max_request_ms);
  return server < client ? AnalysisDeadline{server, true} : AnalysisDeadline{client, false};
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

grpc::Status PeopleService::Busy(const InflightLimit::Slot& slot) const {
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      slot.waited_ms() > 0
          ? absl::StrCat("server busy: waited ", static_cast<int>(slot.waited_ms()),
                         " ms for one of ", analyses_.max_inflight(),
                         " analysis slots; retry shortly or send fewer frames")
          : absl::StrCat("server busy: ", analyses_.max_inflight(), " analyses running and ",
                         analyses_.max_waiting(), " waiting; retry shortly"));
}

PeopleService::PeopleService(core::StatusOr<std::unique_ptr<identity::Gallery>> gallery,
                             core::StatusOr<std::unique_ptr<pipeline::Pipeline>> pipeline,
                             core::ImageLimits limits, const ServerConfig& admission,
                             StreamTrackersConfig tracking, TokenCheck access)
    : gallery_(std::move(gallery)),
      pipeline_(std::move(pipeline)),
      limits_(limits),
      analyses_(admission.max_concurrent_analyses, admission.max_queued_analyses,
                std::chrono::milliseconds(admission.max_queue_wait_ms)),
      max_request_ms_(admission.max_request_ms),
      trackers_(std::move(tracking)),
      access_(std::move(access)) {}

core::StatusOr<identity::Gallery*> PeopleService::Gallery() const {
  if (!gallery_.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the face gallery did not open: ", gallery_.status().message()));
  }
  return gallery_->get();
}

grpc::Status PeopleService::Analyze(grpc::ServerContext* context,
                                    const pmf::v1::AnalyzeRequest* request,
                                    pmf::v1::AnalyzeResponse* response) {
  return GuardRpc(*context, access_, RpcName("Analyze"),
                  [&] { return DoAnalyze(*context, *request, response); });
}

grpc::Status PeopleService::DoAnalyze(const grpc::ServerContext& context,
                                      const pmf::v1::AnalyzeRequest& request,
                                      pmf::v1::AnalyzeResponse* response) {
  const auto call_start = std::chrono::steady_clock::now();
  if (const core::Status valid = ValidateRequest(request); !valid.ok()) {
    return ToGrpcStatus(valid);
  }

  const AnalysisDeadline deadline = DeadlineFor(context, call_start, max_request_ms_);
  const InflightLimit::Slot slot(analyses_, deadline.at);
  if (!slot.acquired()) return Busy(slot);
  const auto decode_start = std::chrono::steady_clock::now();
  auto image = ImageFromRequest(request, limits_);
  if (!image.ok()) return ToGrpcStatus(image.status());
  const double decode_ms = MillisecondsSince(decode_start);

  if (!pipeline_.ok()) {
    return grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        absl::StrCat("the pose pipeline did not load: ", pipeline_.status().message()));
  }
  // A client that gave up (deadline, cancel) while its image decoded or
  // waited for the network does not get the network.
  if (context.IsCancelled()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the client cancelled the call");
  }
  auto options = OptionsFromRequest(request);
  if (!options.ok()) return ToGrpcStatus(options.status());
  options->now_ms =
      request.has_timestamp() ? TimeUtil::TimestampToMilliseconds(request.timestamp()) : NowMs();
  options->gallery_now_ms = NowMs();
  std::shared_ptr<pipeline::StreamMemory> memory;
  if (!request.stream_id().empty()) {
    const core::Status found = trackers_.With(request.stream_id(), /*create=*/true, NowMs(),
                                              [&](StreamState& stream) -> core::Status {
                                                memory = stream.memory;
                                                return absl::OkStatus();
                                              });
    if (!found.ok()) return ToGrpcStatus(found);
  }
  options->memory = memory.get();
  options->recompute_all = request.recompute_all();
  options->deadline = deadline.at;
  auto analysis = (*pipeline_)->Analyze(*image, *options);
  if (!analysis.ok()) {
    if (deadline.server_limit && absl::IsDeadlineExceeded(analysis.status())) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          absl::StrCat(analysis.status().message(), ": the call took longer than ",
                                       max_request_ms_, " ms (limits.max_request_ms)"));
    }
    return ToGrpcStatus(analysis.status());
  }

  if (slot.waited_ms() > 0) {
    pmf::v1::StageTiming* queue_timing = response->add_timings();
    queue_timing->set_stage("queue");
    queue_timing->set_milliseconds(slot.waited_ms());
  }
  pmf::v1::StageTiming* decode_timing = response->add_timings();
  decode_timing->set_stage("decode");
  decode_timing->set_milliseconds(decode_ms);
  ToProto(*analysis, response);
  if (options->features.social) {
    // A one-off person's zone; a tracked one's is the track's (with hysteresis).
    for (pmf::v1::Person& person : *response->mutable_people()) {
      person.set_zone(ZoneOf(person, trackers_.config().social.zones));
    }
  }
  if (!request.stream_id().empty() && WantsTracking(request)) {
    const auto track_start = std::chrono::steady_clock::now();
    if (const core::Status tracked =
            TrackPeople(request, options->now_ms, options->features.social, response);
        !tracked.ok()) {
      return ToGrpcStatus(tracked);
    }
    pmf::v1::StageTiming* timing = response->add_timings();
    timing->set_stage("tracking");
    timing->set_milliseconds(MillisecondsSince(track_start));
  }
  // The whole call on the server, queue included: a client's own latency
  // minus this is the network, (de)serialisation and its own work.
  pmf::v1::StageTiming* total = response->add_timings();
  total->set_stage("server_total");
  total->set_milliseconds(MillisecondsSince(call_start));
  response->set_stream_id(request.stream_id());
  *response->mutable_timestamp() =
      request.has_timestamp() ? request.timestamp() : TimeUtil::GetCurrentTime();
  spdlog::debug("Analyze: {}x{} px, {} people", analysis->image_width, analysis->image_height,
                analysis->people.size());
  return grpc::Status::OK;
}

core::Status PeopleService::TrackPeople(const pmf::v1::AnalyzeRequest& request, std::int64_t now_ms,
                                        bool social, pmf::v1::AnalyzeResponse* response) {
  std::vector<tracking::Observation> observations;
  observations.reserve(static_cast<std::size_t>(response->people_size()));
  for (const pmf::v1::Person& person : response->people()) {
    observations.push_back(ObservationFromPerson(person));
  }
  return trackers_.With(
      request.stream_id(), /*create=*/true, NowMs(), [&](StreamState& stream) -> core::Status {
        const std::vector<tracking::Assignment> assignments =
            stream.tracker.Update(observations, now_ms);
        for (const tracking::Assignment& assignment : assignments) {
          pmf::v1::Person* person = response->mutable_people(assignment.observation);
          person->set_track_id(assignment.track_id);
          person->set_track_score(static_cast<float>(assignment.scores.general));
          // A tracked person's height is the track's, smoothed over frames.
          if (const tracking::Track* track = stream.tracker.Find(assignment.track_id)) {
            if (const auto stature = tracking::MedianStature(*track)) {
              person->set_height(static_cast<float>(*stature));
            }
          }
          if (social) {
            stream.social.Observe(assignment.track_id, now_ms, trackers_.config().social, person,
                                  response);
          }
          stream.last_seen_as[assignment.track_id] = *person;
        }
        // Forgotten tracks take their last observation with them. One set of
        // the live ids, not a Find (a linear scan) per remembered track.
        std::unordered_set<std::string_view> live;
        for (const tracking::Track* track : stream.tracker.Tracks()) live.insert(track->id);
        std::erase_if(stream.last_seen_as,
                      [&](const auto& entry) { return !live.contains(entry.first); });
        stream.social.ForgetGone([&](std::string_view id) { return live.contains(id); }, now_ms,
                                 response);
        return absl::OkStatus();
      });
}

grpc::Status PeopleService::StreamAnalyze(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<pmf::v1::AnalyzeResponse, pmf::v1::AnalyzeRequest>* stream) {
  return GuardRpc(*context, access_, RpcName("StreamAnalyze"), [&]() -> grpc::Status {
    // Requests without a stream_id share one generated for this call, so a
    // stream is tracked without the client naming it.
    // It ends with the call: nobody can send it frames afterwards, and a
    // robot reconnecting again and again must not pile up streams until
    // tracking.max_streams refuses new ones.
    const std::string call_stream = "stream-" + core::NewUuidV4();
    struct DropAtEnd {
      StreamTrackers& trackers;
      const std::string& id;
      ~DropAtEnd() { trackers.Drop(id); }
    } drop_at_end{trackers_, call_stream};
    pmf::v1::AnalyzeRequest request;
    while (stream->Read(&request)) {
      if (request.stream_id().empty()) request.set_stream_id(call_stream);
      pmf::v1::AnalyzeResponse response;
      const grpc::Status status = DoAnalyze(*context, request, &response);
      // One bad frame ends the call with its status: the client learns which
      // frame failed, and frames after it are not silently dropped.
      if (!status.ok()) return status;
      if (!stream->Write(response)) {
        return grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading");
      }
    }
    return grpc::Status::OK;
  });
}

namespace {

// The track, or NOT_FOUND naming it.
core::StatusOr<const tracking::Track*> FindTrack(const StreamState& stream, std::string_view id,
                                                 std::string_view stream_id) {
  if (id.empty()) return absl::InvalidArgumentError("track_id is required");
  const tracking::Track* track = stream.tracker.Find(id);
  if (track == nullptr) {
    return absl::NotFoundError(absl::StrCat("no track \"", std::string(id), "\" in stream \"",
                                            std::string(stream_id), "\""));
  }
  return track;
}

void AddTrack(const StreamState& stream, const tracking::Track& track, std::string_view stream_id,
              pmf::v1::TrackedPerson* out) {
  const auto last = stream.last_seen_as.find(track.id);
  TrackToProto(track, stream_id, last == stream.last_seen_as.end() ? nullptr : &last->second,
               stream.tracker.ForgetScoreOf(track, track.last_seen_ms), out);
}

}  // namespace

grpc::Status PeopleService::ListTrackedPeople(grpc::ServerContext* context,
                                              const pmf::v1::ListTrackedPeopleRequest* request,
                                              pmf::v1::ListTrackedPeopleResponse* response) {
  return GuardRpc(*context, access_, RpcName("ListTrackedPeople"), [&]() -> grpc::Status {
    return ToGrpcStatus(trackers_.With(
        request->stream_id(), false, NowMs(), [&](StreamState& stream) -> core::Status {
          for (const tracking::Track* track : stream.tracker.Tracks()) {
            AddTrack(stream, *track, request->stream_id(), response->add_people());
          }
          return absl::OkStatus();
        }));
  });
}

grpc::Status PeopleService::GetTrackedPerson(grpc::ServerContext* context,
                                             const pmf::v1::GetTrackedPersonRequest* request,
                                             pmf::v1::TrackedPerson* response) {
  return GuardRpc(*context, access_, RpcName("GetTrackedPerson"), [&]() -> grpc::Status {
    return ToGrpcStatus(trackers_.With(
        request->stream_id(), false, NowMs(), [&](StreamState& stream) -> core::Status {
          PMF_ASSIGN_OR_RETURN(const tracking::Track* track,
                               FindTrack(stream, request->track_id(), request->stream_id()));
          AddTrack(stream, *track, request->stream_id(), response);
          return absl::OkStatus();
        }));
  });
}

grpc::Status PeopleService::SetTrackRole(grpc::ServerContext* context,
                                         const pmf::v1::SetTrackRoleRequest* request,
                                         pmf::v1::TrackedPerson* response) {
  return GuardRpc(*context, access_, RpcName("SetTrackRole"), [&]() -> grpc::Status {
    const auto role = RoleFromProto(request->role());
    if (!role.ok()) return ToGrpcStatus(role.status());
    return ToGrpcStatus(trackers_.With(
        request->stream_id(), false, NowMs(), [&](StreamState& stream) -> core::Status {
          PMF_ASSIGN_OR_RETURN(const tracking::Track* track,
                               FindTrack(stream, request->track_id(), request->stream_id()));
          stream.tracker.SetRole(track->id, *role);
          AddTrack(stream, *track, request->stream_id(), response);
          return absl::OkStatus();
        }));
  });
}

grpc::Status PeopleService::ResetTracker(grpc::ServerContext* context,
                                         const pmf::v1::ResetTrackerRequest* request,
                                         pmf::v1::ResetTrackerResponse* response) {
  return GuardRpc(*context, access_, RpcName("ResetTracker"), [&]() -> grpc::Status {
    return ToGrpcStatus(trackers_.With(request->stream_id(), false, NowMs(),
                                       [&](StreamState& stream) -> core::Status {
                                         response->set_removed_tracks(stream.tracker.Reset());
                                         stream.last_seen_as.clear();
                                         stream.social.Clear();
                                         return absl::OkStatus();
                                       }));
  });
}

grpc::Status PeopleService::FindPeople(grpc::ServerContext* context,
                                       const pmf::v1::FindPeopleRequest* request,
                                       pmf::v1::FindPeopleResponse* response) {
  return GuardRpc(*context, access_, RpcName("FindPeople"), [&]() -> grpc::Status {
    return ToGrpcStatus(trackers_.With(
        request->stream_id(), false, NowMs(), [&](StreamState& stream) -> core::Status {
          for (const tracking::Track* track : stream.tracker.Tracks()) {
            const auto last = stream.last_seen_as.find(track->id);
            if (last != stream.last_seen_as.end() && MatchesQuery(*request, last->second)) {
              AddTrack(stream, *track, request->stream_id(), response->add_people());
            }
          }
          return absl::OkStatus();
        }));
  });
}

grpc::Status PeopleService::DescribePerson(grpc::ServerContext* context,
                                           const pmf::v1::DescribePersonRequest* request,
                                           pmf::v1::DescribePersonResponse* response) {
  return GuardRpc(*context, access_, RpcName("DescribePerson"), [&]() -> grpc::Status {
    return ToGrpcStatus(trackers_.With(
        request->stream_id(), false, NowMs(), [&](StreamState& stream) -> core::Status {
          PMF_ASSIGN_OR_RETURN(const tracking::Track* track,
                               FindTrack(stream, request->track_id(), request->stream_id()));
          const auto last = stream.last_seen_as.find(track->id);
          response->set_sentence(last == stream.last_seen_as.end() ? "a person"
                                                                   : DescribeInWords(last->second));
          return absl::OkStatus();
        }));
  });
}

grpc::Status PeopleService::LearnFace(grpc::ServerContext* context,
                                      const pmf::v1::LearnFaceRequest* request,
                                      pmf::v1::FaceIdentity* response) {
  return GuardRpc(*context, access_, RpcName("LearnFace"),
                  [&] { return DoLearnFace(*context, *request, response); });
}

grpc::Status PeopleService::DoLearnFace(const grpc::ServerContext& context,
                                        const pmf::v1::LearnFaceRequest& request,
                                        pmf::v1::FaceIdentity* response) {
  const auto call_start = std::chrono::steady_clock::now();
  if (request.name().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "LearnFace needs a name");
  }
  if (const core::Status name = identity::ValidateName(request.name()); !name.ok()) {
    return ToGrpcStatus(name);
  }
  std::optional<core::Box> hint;
  if (request.has_face_bbox()) {
    const auto& b = request.face_bbox();
    if (!(b.width() > 0 && b.height() > 0) || !std::isfinite(b.x()) || !std::isfinite(b.y())) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "face_bbox needs a finite position and a positive width and height");
    }
    hint = core::Box{b.x(), b.y(), b.width(), b.height()};
  }
  const AnalysisDeadline deadline = DeadlineFor(context, call_start, max_request_ms_);
  const InflightLimit::Slot slot(analyses_, deadline.at);
  if (!slot.acquired()) return Busy(slot);
  auto image = ImageFromImageData(request.image(), limits_);
  if (!image.ok()) return ToGrpcStatus(image.status());
  if (!pipeline_.ok()) {
    return grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        absl::StrCat("the pose pipeline did not load: ", pipeline_.status().message()));
  }
  auto learned = (*pipeline_)->LearnFace(*image, request.name(), hint, NowMs());
  if (!learned.ok()) return ToGrpcStatus(learned.status());
  ToProto(*learned, response);
  spdlog::info("LearnFace: {} is identity {}", learned->name, learned->id);
  return grpc::Status::OK;
}

grpc::Status PeopleService::ListFaces(grpc::ServerContext* context,
                                      const pmf::v1::ListFacesRequest*,
                                      pmf::v1::ListFacesResponse* response) {
  return GuardRpc(*context, access_, RpcName("ListFaces"), [&]() -> grpc::Status {
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto identities = (*gallery)->List();
    if (!identities.ok()) return ToGrpcStatus(identities.status());
    for (const identity::Identity& identity : *identities) {
      ToProto(identity, response->add_faces());
    }
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::RenameFace(grpc::ServerContext* context,
                                       const pmf::v1::RenameFaceRequest* request,
                                       pmf::v1::FaceIdentity* response) {
  return GuardRpc(*context, access_, RpcName("RenameFace"), [&]() -> grpc::Status {
    if (request->identity_id().empty() || request->name().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "RenameFace needs an identity_id and a name");
    }
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto renamed = (*gallery)->Rename(request->identity_id(), request->name());
    if (!renamed.ok()) return ToGrpcStatus(renamed.status());
    ToProto(*renamed, response);
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::ForgetFace(grpc::ServerContext* context,
                                       const pmf::v1::ForgetFaceRequest* request,
                                       pmf::v1::ForgetFaceResponse* response) {
  return GuardRpc(*context, access_, RpcName("ForgetFace"), [&]() -> grpc::Status {
    if (request->identity_id().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "ForgetFace needs an identity_id");
    }
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    auto known = (*gallery)->Get(request->identity_id());
    if (!known.ok()) return ToGrpcStatus(known.status());
    if (const core::Status forgot = (*gallery)->Forget(request->identity_id()); !forgot.ok()) {
      return ToGrpcStatus(forgot);
    }
    // Every stored embedding carries its face crop (a thumbnail) in the same row.
    response->set_removed_embeddings(known->embeddings);
    response->set_removed_crops(known->embeddings);
    spdlog::info("ForgetFace: identity {} and its {} embeddings removed", known->id,
                 known->embeddings);
    return grpc::Status::OK;
  });
}

grpc::Status PeopleService::SetAutoLearn(grpc::ServerContext* context,
                                         const pmf::v1::SetAutoLearnRequest* request,
                                         pmf::v1::SetAutoLearnResponse* response) {
  return GuardRpc(*context, access_, RpcName("SetAutoLearn"), [&]() -> grpc::Status {
    auto gallery = Gallery();
    if (!gallery.ok()) return ToGrpcStatus(gallery.status());
    (*gallery)->SetAutoLearn(request->enabled());
    response->set_enabled((*gallery)->auto_learn());
    return grpc::Status::OK;
  });
}

}  // namespace pmf::server
