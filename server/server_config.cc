#include "server/server_config.h"

#include <climits>
#include <fstream>
#include <sstream>
#include <string>

#include <google/protobuf/util/json_util.h>

#include "absl/strings/str_cat.h"
#include "server/config.pb.h"

namespace pmf::server {
namespace {

void ApplyLimits(const pmf::server::Limits& file, ServerConfig* config) {
  if (file.has_max_message_bytes()) {
    // Values beyond int64 cannot pass Validate anyway; clamp so they fail there.
    config->max_message_bytes = file.max_message_bytes() > static_cast<std::uint64_t>(INT64_MAX)
                                    ? INT64_MAX
                                    : static_cast<std::int64_t>(file.max_message_bytes());
  }
  if (file.has_max_pixels()) config->image_limits.max_pixels = file.max_pixels();
  if (file.has_max_side()) config->image_limits.max_side = file.max_side();
  if (file.has_max_concurrent_analyses()) {
    config->max_concurrent_analyses = file.max_concurrent_analyses();
  }
  if (file.has_max_queued_analyses()) config->max_queued_analyses = file.max_queued_analyses();
  if (file.has_max_queue_wait_ms()) config->max_queue_wait_ms = file.max_queue_wait_ms();
  if (file.has_max_people_per_frame()) {
    config->pipeline.max_people_per_frame = file.max_people_per_frame();
  }
  if (file.has_max_request_ms()) config->max_request_ms = file.max_request_ms();
  if (config->max_message_bytes > 0) {
    config->image_limits.max_encoded_bytes = static_cast<std::size_t>(config->max_message_bytes);
  }
}

void ApplyDecoder(const pmf::server::Decoder& file, pose::DecoderConfig* config) {
  if (file.has_min_center_score()) config->min_center_score = file.min_center_score();
  if (file.has_keypoint_vote_threshold()) {
    config->keypoint_vote_threshold = file.keypoint_vote_threshold();
  }
  if (file.has_min_person_score()) config->min_person_score = file.min_person_score();
  if (file.has_max_people()) config->max_people = file.max_people();
  if (file.has_orphan_nose_score()) config->orphan_nose_score = file.orphan_nose_score();
}

core::Status ApplyPose(const pmf::server::Pose& file, pose::MoveNetConfig* config) {
  if (file.has_backend()) {
    const auto backend = pose::ParseBackend(file.backend());
    if (!backend.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("pose settings: ", backend.status().message()));
    }
    config->backend = *backend;
  }
  if (file.has_model_path()) config->model_path = file.model_path();
  if (file.has_xnnpack_model_path()) config->xnnpack_model_path = file.xnnpack_model_path();
  if (file.has_input_width()) config->input_width = file.input_width();
  if (file.has_input_height()) config->input_height = file.input_height();
  if (file.has_num_threads()) config->num_threads = file.num_threads();
  if (file.has_instances()) config->instances = file.instances();
  ApplyDecoder(file.decoder(), &config->decoder);
  return absl::OkStatus();
}

void ApplySecondLook(const pmf::server::Pose& file, pose::SmallPeopleConfig* config) {
  if (file.has_second_look_max_people()) config->max_people = file.second_look_max_people();
  if (file.has_second_look_crops_per_pass()) {
    config->crops_per_pass = file.second_look_crops_per_pass();
  }
}

// `path` as written in the config file, relative to the file's directory.
std::filesystem::path FromConfigDir(const std::string& path,
                                    const std::filesystem::path& base_dir) {
  return std::filesystem::path(path).is_absolute() ? std::filesystem::path(path) : base_dir / path;
}

core::Status ApplyCamera(const pmf::server::Camera& file, const std::filesystem::path& base_dir,
                         pipeline::PipelineConfig* config) {
  if (file.has_horizontal_fov_deg()) config->horizontal_fov_deg = file.horizontal_fov_deg();
  for (const auto& [name, path] : file.calibration_profiles()) {
    if (name.empty()) return absl::InvalidArgumentError("camera.calibration_profiles: empty name");
    if (path.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("camera.calibration_profiles[\"", name, "\"]: empty file path"));
    }
    const std::filesystem::path resolved = FromConfigDir(path, base_dir);
    auto profile = geometry::LoadProfile(resolved.string());
    if (!profile.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("camera.calibration_profiles[\"", name,
                                                     "\"]: ", profile.status().message()));
    }
    config->profiles.emplace(name, *std::move(profile));
  }
  if (file.has_default_profile()) config->default_profile = file.default_profile();
  return absl::OkStatus();
}

void ApplyPosture(const pmf::server::Posture& file, geometry::PostureConfig* config) {
  if (file.has_min_keypoint_score()) config->min_keypoint_score = file.min_keypoint_score();
  if (file.has_min_score()) config->min_score = file.min_score();
  if (file.has_min_margin()) config->min_margin = file.min_margin();
}

core::Status ApplyFaces(const pmf::server::Faces& file, ServerConfig* config) {
  if (file.has_match_threshold()) config->gallery.match_threshold = file.match_threshold();
  if (file.has_auto_learn()) config->gallery.auto_learn = file.auto_learn();
  if (file.has_max_embeddings_per_identity()) {
    config->gallery.max_embeddings_per_identity = file.max_embeddings_per_identity();
  }
  if (file.has_max_identities()) config->gallery.max_identities = file.max_identities();
  if (file.has_detector()) {
    const auto kind = face::ParseKind(file.detector());
    if (!kind.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("faces.detector: ", kind.status().message()));
    }
    config->pipeline.face.detector.kind = *kind;
  }
  if (file.has_embedding_backend()) {
    const auto backend = face::ParseEmbeddingBackend(file.embedding_backend());
    if (!backend.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("faces.embedding_backend: ", backend.status().message()));
    }
    config->pipeline.face.embedder.backend = *backend;
  }
  if (file.has_min_face_px()) config->pipeline.face.quality.min_face_px = file.min_face_px();
  if (file.has_min_sharpness()) config->pipeline.face.quality.min_sharpness = file.min_sharpness();
  return absl::OkStatus();
}

void ApplyFollowing(const pmf::server::Following& file, FollowingConfig* config) {
  identify::AppearanceModelConfig& model = config->model;
  if (file.has_model_images()) model.model_images = file.model_images();
  if (file.has_min_features()) model.min_features = file.min_features();
  if (file.has_threshold_fraction()) model.threshold_fraction = file.threshold_fraction();
  if (file.has_representatives()) model.representatives = file.representatives();
  follow::FollowConfig& follow = config->follow;
  if (file.has_desired_distance_m()) follow.desired_distance_m = file.desired_distance_m();
  if (file.has_max_linear_mps()) follow.max_linear_mps = file.max_linear_mps();
  if (file.has_max_linear_accel_mps2()) follow.max_linear_accel_mps2 = file.max_linear_accel_mps2();
  if (file.has_max_angular_radps()) follow.max_angular_radps = file.max_angular_radps();
  if (file.has_max_angular_accel_radps2()) {
    follow.max_angular_accel_radps2 = file.max_angular_accel_radps2();
  }
  if (file.has_predict_for_s()) follow.predict_for_s = file.predict_for_s();
  if (file.has_max_turn_frames()) config->max_turn_frames = file.max_turn_frames();
}

core::Status ApplyTracking(const pmf::server::Tracking& file, StreamTrackersConfig* config) {
  tracking::TrackerConfig& tracker = config->tracker;
  if (file.has_face_weight()) tracker.face_weight = file.face_weight();
  if (file.has_color_weight()) tracker.color_weight = file.color_weight();
  if (file.has_pose_weight()) tracker.pose_weight = file.pose_weight();
  if (file.has_match_threshold()) tracker.match_threshold = file.match_threshold();
  if (file.has_association()) {
    if (file.association() == "greedy") {
      tracker.association = tracking::TrackerConfig::Association::kGreedy;
    } else if (file.association() == "hungarian") {
      tracker.association = tracking::TrackerConfig::Association::kHungarian;
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "tracking.association is \"", file.association(), "\"; use greedy or hungarian"));
    }
  }
  if (file.has_forget_after_s()) tracker.forget_none.th_t_s = file.forget_after_s();
  if (file.has_operator_forget_after_s()) {
    tracker.forget_operator.th_t_s = file.operator_forget_after_s();
  }
  if (file.has_vip_forget_after_s()) tracker.forget_vip.th_t_s = file.vip_forget_after_s();
  if (file.has_idle_stream_expiry_s()) config->idle_expiry_s = file.idle_stream_expiry_s();
  if (file.has_max_streams()) config->max_streams = file.max_streams();
  return absl::OkStatus();
}

void ApplyAccess(const pmf::server::Access& file, const std::filesystem::path& base_dir,
                 AccessConfig* config) {
  if (file.has_token_file()) config->token_file = FromConfigDir(file.token_file(), base_dir);
  if (file.has_tls_cert_file()) {
    config->tls_cert_file = FromConfigDir(file.tls_cert_file(), base_dir);
  }
  if (file.has_tls_key_file()) config->tls_key_file = FromConfigDir(file.tls_key_file(), base_dir);
}

void ApplyReuse(const pmf::server::Reuse& file, pipeline::ReuseConfig* config) {
  if (file.has_face_recheck_ms()) config->face_recheck_ms = file.face_recheck_ms();
  if (file.has_min_overlap()) config->min_overlap = file.min_overlap();
  if (file.has_min_overlap_ratio()) config->min_overlap_ratio = file.min_overlap_ratio();
  if (file.has_max_frame_gap_ms()) config->max_frame_gap_ms = file.max_frame_gap_ms();
  if (file.has_max_carried_distance()) {
    config->max_carried_distance = file.max_carried_distance();
  }
}

}  // namespace

core::Status ServerConfig::Validate() const {
  // gRPC takes the receive limit as an int.
  if (max_message_bytes <= 0 || max_message_bytes > INT_MAX) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limits.max_message_bytes is ", max_message_bytes, "; it must be in [1, ", INT_MAX, "]"));
  }
  if (max_concurrent_analyses < 1) {
    return absl::InvalidArgumentError(absl::StrCat("limits.max_concurrent_analyses is ",
                                                   max_concurrent_analyses, "; it must be >= 1"));
  }
  if (max_queued_analyses < 0 || max_queue_wait_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_queued_analyses (", max_queued_analyses,
                     ") and limits.max_queue_wait_ms (", max_queue_wait_ms, ") must be >= 0"));
  }
  if (max_request_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("limits.max_request_ms is ", max_request_ms, "; it must be >= 0 (0 = none)"));
  }
  if (const core::Status status = image_limits.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("limits: ", status.message()));
  }
  PMF_RETURN_IF_ERROR(access.Validate());
  if (const core::Status status = following.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("following: ", status.message()));
  }
  // The gallery's path is filled from the data dir at start when empty.
  identity::GalleryConfig faces = gallery;
  if (faces.path.empty()) faces.path = "faces.db";
  if (const core::Status status = faces.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("faces: ", status.message()));
  }
  if (const core::Status status = pipeline.Validate(); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("pipeline settings: ", status.message()));
  }
  return tracking.Validate();
}

core::StatusOr<ServerConfig> ParseServerConfig(std::string_view json,
                                               const std::filesystem::path& base_dir) {
  pmf::server::ServerConfigFile file;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // a typo must not silently fall back to a default
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &file, options);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config does not match server/config.proto (unknown key, wrong type or bad JSON): ",
        std::string(parsed.message())));
  }
  ServerConfig config;
  ApplyLimits(file.limits(), &config);
  PMF_RETURN_IF_ERROR(ApplyPose(file.pose(), &config.pipeline.pose));
  ApplySecondLook(file.pose(), &config.pipeline.small_people);
  PMF_RETURN_IF_ERROR(ApplyCamera(file.camera(), base_dir, &config.pipeline));
  ApplyPosture(file.posture(), &config.pipeline.posture);
  if (file.clothing().has_clusters()) config.pipeline.color.clusters = file.clothing().clusters();
  PMF_RETURN_IF_ERROR(ApplyFaces(file.faces(), &config));
  PMF_RETURN_IF_ERROR(ApplyTracking(file.tracking(), &config.tracking));
  ApplyReuse(file.reuse(), &config.tracking.reuse);
  ApplyAccess(file.access(), base_dir, &config.access);
  ApplyFollowing(file.following(), &config.following);
  PMF_RETURN_IF_ERROR(config.Validate());
  return config;
}

core::StatusOr<ServerConfig> LoadServerConfig(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("cannot read config file ", path.string()));
  }
  std::ostringstream text;
  text << in.rdbuf();
  auto config = ParseServerConfig(text.str(), path.parent_path());
  if (!config.ok()) {
    return absl::Status(config.status().code(), absl::StrCat("config file ", path.string(), ": ",
                                                             config.status().message()));
  }
  return config;
}

}  // namespace pmf::server
