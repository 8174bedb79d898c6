#include "server/config_fields.h"

#include <array>
#include <utility>

namespace pmf::server {
namespace {

template <class Enum>
using Names = std::span<const std::pair<std::string_view, Enum>>;

// An enum member as one of its spellings in the file.
template <class Enum>
void ChoiceField(ConfigFieldVisitor& visitor, std::string_view key, Enum& value,
                 Names<Enum> names) {
  std::vector<std::string_view> spellings;
  std::string name;
  for (const auto& [spelling, option] : names) {
    spellings.push_back(spelling);
    if (option == value) name = spelling;
  }
  visitor.Choice(key, name, spellings);
  for (const auto& [spelling, option] : names) {
    if (spelling == name) value = option;
  }
}

constexpr std::array<std::pair<std::string_view, pose::MoveNetConfig::Backend>, 2> kPoseBackends{
    {{"xnnpack", pose::MoveNetConfig::Backend::kXnnpack},
     {"opencv", pose::MoveNetConfig::Backend::kOpenCvDnn}}};
constexpr std::array<std::pair<std::string_view, face::FaceDetectorConfig::Kind>, 4> kFaceDetectors{
    {{"keypoints", face::FaceDetectorConfig::Kind::kKeypoints},
     {"hog", face::FaceDetectorConfig::Kind::kHog},
     {"cnn", face::FaceDetectorConfig::Kind::kCnn},
     {"haar", face::FaceDetectorConfig::Kind::kHaar}}};
constexpr std::array<std::pair<std::string_view, face::EmbeddingBackend>, 2> kEmbeddingBackends{
    {{"xnnpack", face::EmbeddingBackend::kXnnpack}, {"dlib", face::EmbeddingBackend::kDlib}}};
constexpr std::array<std::pair<std::string_view, tracking::TrackerConfig::Association>, 2>
    kAssociations{{{"greedy", tracking::TrackerConfig::Association::kGreedy},
                   {"hungarian", tracking::TrackerConfig::Association::kHungarian}}};
constexpr std::array<std::pair<std::string_view, geometry::DistanceInterpolation>, 2>
    kInterpolations{{{"inverse_length", geometry::DistanceInterpolation::kInverseLength},
                     {"length", geometry::DistanceInterpolation::kLength}}};
constexpr std::array<std::pair<std::string_view, follow::SgbmMode>, 3> kSgbmModes{
    {{"sgbm", follow::SgbmMode::kFivePaths},
     {"hh", follow::SgbmMode::kEightPaths},
     {"sgbm_3way", follow::SgbmMode::kThreeWay}}};

void VisitLimits(ConfigFieldVisitor& v, ServerConfig& c) {
  v.Int64("limits.max_message_bytes", c.max_message_bytes);
  v.Int64("limits.max_pixels", c.image_limits.max_pixels);
  v.Int("limits.max_side", c.image_limits.max_side);
  v.Int("limits.max_concurrent_analyses", c.max_concurrent_analyses);
  v.Int("limits.max_queued_analyses", c.max_queued_analyses);
  v.Int("limits.max_queue_wait_ms", c.max_queue_wait_ms);
  v.Int("limits.max_people_per_frame", c.pipeline.max_people_per_frame);
  v.Int("limits.max_request_ms", c.max_request_ms);
}

void VisitPose(ConfigFieldVisitor& v, pose::MoveNetConfig& pose,
               pose::SmallPeopleConfig& second_look) {
  v.Text("pose.model_path", pose.model_path);
  v.Int("pose.input_width", pose.input_width);
  v.Int("pose.input_height", pose.input_height);
  v.Int("pose.num_threads", pose.num_threads);
  ChoiceField<pose::MoveNetConfig::Backend>(v, "pose.backend", pose.backend, kPoseBackends);
  v.Text("pose.xnnpack_model_path", pose.xnnpack_model_path);
  v.Int("pose.instances", pose.instances);
  v.Float("pose.decoder.min_center_score", pose.decoder.min_center_score);
  v.Float("pose.decoder.keypoint_vote_threshold", pose.decoder.keypoint_vote_threshold);
  v.Float("pose.decoder.min_person_score", pose.decoder.min_person_score);
  v.Int("pose.decoder.max_people", pose.decoder.max_people);
  v.Float("pose.decoder.orphan_nose_score", pose.decoder.orphan_nose_score);
  v.Int("pose.second_look_max_people", second_look.max_people);
  v.Int("pose.second_look_crops_per_pass", second_look.crops_per_pass);
  v.Float("pose.second_look_max_input_height_px", second_look.max_input_height_px);
  v.Float("pose.second_look_context", second_look.context);
}

void VisitPersonStages(ConfigFieldVisitor& v, pipeline::PipelineConfig& p) {
  v.Double("camera.horizontal_fov_deg", p.horizontal_fov_deg);
  v.Text("camera.default_profile", p.default_profile);
  v.Double("camera.height_m", p.camera_height_m);

  geometry::PositionConfig& position = p.position;
  v.Float("position.min_keypoint_score", position.min_keypoint_score);
  v.Double("position.reference_distance_m", position.reference_distance_m);
  ChoiceField<geometry::DistanceInterpolation>(v, "position.interpolation", position.interpolation,
                                               kInterpolations);
  v.Bool("position.neck_to_nose_with_body_limbs", position.neck_to_nose_with_body_limbs);
  v.Bool("position.arms_with_body_limbs", position.arms_with_body_limbs);
  v.Double("position.agreement_band", position.agreement_band);
  v.Double("position.min_limb_length_px", position.min_limb_length_px);

  geometry::PostureConfig& posture = p.posture;
  v.Float("posture.min_keypoint_score", posture.min_keypoint_score);
  v.Double("posture.min_score", posture.min_score);
  v.Double("posture.min_margin", posture.min_margin);
  v.Double("posture.edge_margin", posture.edge_margin);
  v.Float("posture.trusted_edge_score", posture.trusted_edge_score);
  v.Float("posture.full_evidence_score", posture.full_evidence_score);

  v.Float("gestures.min_keypoint_score", p.gestures.min_keypoint_score);
  v.Double("gestures.min_pointing_extension", p.gestures.min_pointing_extension);

  color::ColorConfig& color = p.color;
  v.Int("clothing.clusters", color.clusters);
  v.Int("clothing.max_samples", color.max_samples);
  v.Int("clothing.max_iterations", color.max_iterations);
  v.Int("clothing.attempts", color.attempts);
  v.Float("clothing.merge_delta_e", color.merge_delta_e);
  v.Float("clothing.min_keypoint_score", color.min_keypoint_score);
  v.Bool("clothing.exclude_skin", color.exclude_skin);
  v.Float("clothing.min_garment_share", color.min_garment_share);

  v.Float("social.stature_min_keypoint_score", p.stature.min_keypoint_score);
  v.Double("social.min_stature_m", p.stature.min_stature_m);
  v.Double("social.max_stature_m", p.stature.max_stature_m);
  geometry::AttentionConfig& attention = p.attention;
  v.Float("social.attention_min_keypoint_score", attention.min_keypoint_score);
  v.Double("social.attention_frontal_yaw", attention.frontal_yaw);
  v.Double("social.attention_yaw_band", attention.yaw_band);
  v.Double("social.attention_level_pitch", attention.level_pitch);
  v.Double("social.attention_pitch_band", attention.pitch_band);
  v.Double("social.attention_min_score", attention.min_score);
}

void VisitFaces(ConfigFieldVisitor& v, identity::GalleryConfig& gallery,
                pipeline::FaceStageConfig& face) {
  v.Float("faces.match_threshold", gallery.match_threshold);
  v.Bool("faces.auto_learn", gallery.auto_learn);
  v.Int("faces.max_embeddings_per_identity", gallery.max_embeddings_per_identity);
  v.Int("faces.max_identities", gallery.max_identities);
  v.Float("faces.min_new_embedding_distance", gallery.min_new_embedding_distance);
  v.Float("faces.max_learn_distance", gallery.max_learn_distance);
  v.Float("faces.tracked_match_threshold", gallery.tracked_match_threshold);
  v.Bool("faces.forget_strangers_when_full", gallery.forget_strangers_when_full);

  face::FaceDetectorConfig& detector = face.detector;
  ChoiceField<face::FaceDetectorConfig::Kind>(v, "faces.detector", detector.kind, kFaceDetectors);
  v.Float("faces.detector_min_keypoint_score", detector.min_keypoint_score);
  v.Int("faces.detector_upsample", detector.upsample);
  v.Double("faces.haar_scale_factor", detector.haar_scale_factor);
  v.Int("faces.haar_min_neighbors", detector.haar_min_neighbors);
  v.Text("faces.cnn_model_path", detector.cnn_model_path);
  v.Text("faces.haar_cascade_path", detector.haar_cascade_path);

  v.Float("faces.min_face_px", face.quality.min_face_px);
  v.Double("faces.min_sharpness", face.quality.min_sharpness);
  v.Float("faces.min_detector_confidence", face.quality.min_detector_confidence);

  face::FaceEmbedderConfig& embedder = face.embedder;
  ChoiceField<face::EmbeddingBackend>(v, "faces.embedding_backend", embedder.backend,
                                      kEmbeddingBackends);
  v.Text("faces.landmarks_model_path", embedder.landmarks_model_path);
  v.Text("faces.embedding_model_path", embedder.embedding_model_path);
  v.Double("faces.chip_padding", embedder.chip_padding);
  v.Int("faces.embedding_batch_size", embedder.batch_size);
  v.Int("faces.embedding_workers", embedder.workers);
}

void VisitTracking(ConfigFieldVisitor& v, StreamTrackersConfig& streams) {
  tracking::TrackerConfig& t = streams.tracker;
  v.Double("tracking.face_weight", t.face_weight);
  v.Double("tracking.color_weight", t.color_weight);
  v.Double("tracking.pose_weight", t.pose_weight);
  v.Double("tracking.match_threshold", t.match_threshold);
  ChoiceField<tracking::TrackerConfig::Association>(v, "tracking.association", t.association,
                                                    kAssociations);
  v.Double("tracking.forget_after_s", t.forget_none.th_t_s);
  v.Double("tracking.operator_forget_after_s", t.forget_operator.th_t_s);
  v.Double("tracking.vip_forget_after_s", t.forget_vip.th_t_s);
  v.Double("tracking.forget_full_weight", t.forget_none.th_w);
  v.Double("tracking.operator_forget_full_weight", t.forget_operator.th_w);
  v.Double("tracking.vip_forget_full_weight", t.forget_vip.th_w);
  v.Int("tracking.color_fifo_size", t.color_fifo_size);
  v.Int("tracking.stature_fifo_size", t.stature_fifo_size);
  v.Double("tracking.color_scale_de", t.color_scale_de);
  v.Double("tracking.process_noise_accel", t.process_noise_accel);
  v.Double("tracking.measurement_noise_m", t.measurement_noise_m);
  v.Double("tracking.low_rate_dt_s", t.low_rate_dt_s);
  v.Double("tracking.v_max_mps", t.v_max_mps);
  v.Double("tracking.initial_velocity_std_mps", t.initial_velocity_std_mps);
  v.Double("tracking.idle_stream_expiry_s", streams.idle_expiry_s);
  geometry::EngagementConfig& zones = streams.social.zones;
  v.Double("social.zone_near_m", zones.near_m);
  v.Double("social.zone_far_m", zones.far_m);
  v.Double("social.zone_half_angle_deg", zones.half_angle_deg);
  v.Double("social.zone_hysteresis_m", zones.hysteresis_m);
  v.Double("social.zone_hysteresis_deg", zones.hysteresis_deg);
  geometry::WavingConfig& waving = streams.social.waving;
  v.Float("social.waving_min_keypoint_score", waving.min_keypoint_score);
  v.Int64("social.waving_window_ms", waving.window_ms);
  v.Int64("social.waving_min_span_ms", waving.min_span_ms);
  v.Double("social.waving_sustained_share", waving.sustained_share);
  v.Double("social.waving_raised_share", waving.raised_share);
  v.Int("social.waving_min_reversals", waving.min_reversals);
  v.Double("social.waving_min_swing", waving.min_swing);
  v.Int64("social.attention_window_ms", streams.social.attention_window_ms);
  v.Int("tracking.max_streams", streams.max_streams);

  pipeline::ReuseConfig& reuse = streams.reuse;
  v.Int64("reuse.face_recheck_ms", reuse.face_recheck_ms);
  v.Double("reuse.min_overlap", reuse.min_overlap);
  v.Double("reuse.min_overlap_ratio", reuse.min_overlap_ratio);
  v.Int64("reuse.max_frame_gap_ms", reuse.max_frame_gap_ms);
  v.Float("reuse.max_carried_distance", reuse.max_carried_distance);
}

void VisitFollowing(ConfigFieldVisitor& v, FollowingConfig& f) {
  identify::AppearanceModelConfig& model = f.model;
  v.Int("following.model_images", model.model_images);
  v.Int("following.min_features", model.min_features);
  v.Double("following.threshold_fraction", model.threshold_fraction);
  v.Int("following.representatives", model.representatives);
  v.Double("following.foreground_depth_m", model.foreground_depth_m);
  v.Double("following.foreground_tolerance_m", model.foreground_tolerance_m);
  v.Double("following.min_threshold", model.min_threshold);
  v.Doubles("following.threshold_distances_m", model.threshold_distances_m);
  v.Double("following.model_distance_m", model.model_distance_m);
  v.Int("following.max_turn_frames", f.max_turn_frames);

  identify::MatchConfig& sift = model.match;
  v.Int("following.sift.max_features", sift.max_features);
  v.Double("following.sift.ratio", sift.ratio);
  v.Double("following.sift.ransac_reprojection_px", sift.ransac_reprojection_px);
  v.Int("following.sift.ransac_iterations", sift.ransac_iterations);
  v.Double("following.sift.ransac_confidence", sift.ransac_confidence);
  v.Bool("following.sift.plausible_homographies_only", sift.plausible_homographies_only);

  v.Bool("following.use_memory", f.identifier.use_memory);
  v.Int("following.neighbours", f.identifier.neighbours);

  follow::FollowConfig& control = f.follow;
  v.Double("following.desired_distance_m", control.desired_distance_m);
  v.Double("following.min_distance_m", control.min_distance_m);
  v.Double("following.max_linear_mps", control.max_linear_mps);
  v.Double("following.max_reverse_mps", control.max_reverse_mps);
  v.Double("following.max_linear_accel_mps2", control.max_linear_accel_mps2);
  v.Double("following.max_angular_radps", control.max_angular_radps);
  v.Double("following.max_angular_accel_radps2", control.max_angular_accel_radps2);
  v.Double("following.linear_gain_per_s", control.linear_gain_per_s);
  v.Double("following.angular_gain_per_s", control.angular_gain_per_s);
  v.Double("following.velocity_feedforward", control.velocity_feedforward);
  v.Double("following.min_score", control.min_score);
  v.Double("following.predict_for_s", control.predict_for_s);
  v.Double("following.forget_after_s", control.forget_after_s);
  v.Double("following.cycle_s", control.cycle_s);

  follow::TargetFilterConfig& filter = control.filter;
  v.Double("following.filter.process_noise_accel_mps2", filter.process_noise_accel_mps2);
  v.Double("following.filter.measurement_noise_m", filter.measurement_noise_m);
  v.Double("following.filter.initial_velocity_std_mps", filter.initial_velocity_std_mps);
  v.Double("following.filter.gate_mahalanobis_sq", filter.gate_mahalanobis_sq);
  v.Int("following.filter.reinitialise_after_gated", filter.reinitialise_after_gated);

  follow::PersonDepthConfig& depth = f.person_depth;
  v.Double("following.person_depth.central_width_fraction", depth.central_width_fraction);
  v.Double("following.person_depth.central_height_fraction", depth.central_height_fraction);
  v.Int("following.person_depth.min_valid_pixels", depth.min_valid_pixels);
  v.Double("following.person_depth.min_valid_fraction", depth.min_valid_fraction);
  v.Double("following.person_depth.cluster_band_m", depth.cluster_band_m);
  v.Double("following.person_depth.min_cluster_fraction", depth.min_cluster_fraction);

  follow::StereoDepthConfig& stereo = f.stereo;
  v.Int("following.stereo.min_disparity", stereo.min_disparity);
  v.Int("following.stereo.num_disparities", stereo.num_disparities);
  v.Int("following.stereo.block_size", stereo.block_size);
  v.Int("following.stereo.p1_per_block_pixel", stereo.p1_per_block_pixel);
  v.Int("following.stereo.p2_per_block_pixel", stereo.p2_per_block_pixel);
  v.Int("following.stereo.disp12_max_diff", stereo.disp12_max_diff);
  v.Int("following.stereo.pre_filter_cap", stereo.pre_filter_cap);
  v.Int("following.stereo.uniqueness_ratio", stereo.uniqueness_ratio);
  v.Int("following.stereo.speckle_window_size", stereo.speckle_window_size);
  v.Int("following.stereo.speckle_range", stereo.speckle_range);
  ChoiceField<follow::SgbmMode>(v, "following.stereo.mode", stereo.mode, kSgbmModes);
  v.Double("following.stereo.rectify_alpha", stereo.rectify_alpha);
  v.Double("following.stereo.min_depth_m", stereo.min_depth_m);
  v.Double("following.stereo.max_depth_m", stereo.max_depth_m);
}

void VisitAccess(ConfigFieldVisitor& v, AccessConfig& access) {
  v.Path("access.token_file", access.token_file);
  v.Path("access.tls_cert_file", access.tls_cert_file);
  v.Path("access.tls_key_file", access.tls_key_file);
}

}  // namespace

void VisitConfigFields(ConfigFieldVisitor& visitor, ServerConfig& config) {
  VisitLimits(visitor, config);
  VisitPose(visitor, config.pipeline.pose, config.pipeline.small_people);
  visitor.Int("pose.keep_warm_idle_ms", config.keep_warm_idle_ms);
  VisitPersonStages(visitor, config.pipeline);
  VisitFaces(visitor, config.gallery, config.pipeline.face);
  VisitTracking(visitor, config.tracking);
  VisitFollowing(visitor, config.following);
  VisitAccess(visitor, config.access);
}

}  // namespace pmf::server
