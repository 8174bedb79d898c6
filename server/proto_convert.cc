#include "server/proto_convert.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

using server::ToProto;  // the enum converters below, declared in the header

std::span<const std::uint8_t> AsBytes(const std::string& data) {
  return {reinterpret_cast<const std::uint8_t*>(data.data()), data.size()};
}

void ToProto(const geometry::Position& position, pmf::v1::Position* out) {
  out->set_x(position.x);
  out->set_y(position.y);
  out->set_theta(position.theta);
  out->set_distance(position.distance);
  out->set_bearing(position.bearing);
  out->set_reference_limb(std::string(geometry::LimbName(position.reference_limb)));
  out->set_distance_source(position.distance_source == geometry::DistanceSource::kLimbs
                               ? pmf::v1::DISTANCE_SOURCE_LIMBS
                               : pmf::v1::DISTANCE_SOURCE_LIMBS_AND_GROUND_CONTACT);
  out->set_distance_sd(position.distance_sd);
}

void ToProto(const geometry::PostureResult& posture, pmf::v1::Person* out) {
  out->set_posture(ToProto(posture.posture));
  pmf::v1::PostureScores* scores = out->mutable_posture_scores();
  scores->set_standing(posture.scores.standing);
  scores->set_sitting(posture.scores.sitting);
  scores->set_lying(posture.scores.lying);
}

void ToProto(const color::ClothingColors& clothing, pmf::v1::Clothing* out) {
  ToProto(clothing.roi, out->mutable_roi());
  for (const color::NamedColor& named : clothing.colors) {
    pmf::v1::ClothingColor* c = out->add_colors();
    c->set_name(named.name);
    c->set_family(ToProto(named.family));
    c->mutable_rgb()->set_r(named.rgb[0]);
    c->mutable_rgb()->set_g(named.rgb[1]);
    c->mutable_rgb()->set_b(named.rgb[2]);
    c->mutable_hsv()->set_h(named.hue_deg);
    c->mutable_hsv()->set_s(named.saturation);
    c->mutable_hsv()->set_v(named.value);
    c->set_fraction(named.fraction);
  }
}

}  // namespace

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

core::StatusOr<core::PixelFormat> FromProto(pmf::v1::PixelFormat format) {
  switch (format) {
    case pmf::v1::PIXEL_FORMAT_RGB8:
      return core::PixelFormat::kRgb8;
    case pmf::v1::PIXEL_FORMAT_BGR8:
      return core::PixelFormat::kBgr8;
    case pmf::v1::PIXEL_FORMAT_RGBA8:
      return core::PixelFormat::kRgba8;
    case pmf::v1::PIXEL_FORMAT_BGRA8:
      return core::PixelFormat::kBgra8;
    case pmf::v1::PIXEL_FORMAT_GRAY8:
      return core::PixelFormat::kGray8;
    case pmf::v1::PIXEL_FORMAT_UNSPECIFIED:
      return absl::InvalidArgumentError("raw.pixel_format is not set");
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("raw.pixel_format ", static_cast<int>(format), " is unknown"));
  }
}

core::StatusOr<cv::Mat> ImageFromRaw(const pmf::v1::RawImage& raw,
                                     const core::ImageLimits& limits) {
  PMF_ASSIGN_OR_RETURN(const core::PixelFormat format, FromProto(raw.pixel_format()));
  return core::ImageFromRaw(raw.width(), raw.height(), format, AsBytes(raw.data()), limits);
}

core::StatusOr<cv::Mat> ImageFromRequest(const pmf::v1::AnalyzeRequest& request,
                                         const core::ImageLimits& limits) {
  switch (request.source_case()) {
    case pmf::v1::AnalyzeRequest::kImage:
      return core::DecodeImage(AsBytes(request.image()), limits);
    case pmf::v1::AnalyzeRequest::kRaw:
      return ImageFromRaw(request.raw(), limits);
    case pmf::v1::AnalyzeRequest::SOURCE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      "AnalyzeRequest has neither `image` (JPEG/PNG bytes) nor `raw` (pixels); set one");
}

core::StatusOr<cv::Mat> ImageFromImageData(const pmf::v1::ImageData& image,
                                           const core::ImageLimits& limits) {
  switch (image.source_case()) {
    case pmf::v1::ImageData::kEncoded:
      return core::DecodeImage(AsBytes(image.encoded()), limits);
    case pmf::v1::ImageData::kRaw:
      return ImageFromRaw(image.raw(), limits);
    case pmf::v1::ImageData::SOURCE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("ImageData has neither `encoded` nor `raw` set; set one");
}

void ToProto(const core::Box& box, pmf::v1::BoundingBox* out) {
  out->set_x(box.x);
  out->set_y(box.y);
  out->set_width(box.width);
  out->set_height(box.height);
}

void ToProto(const core::Person& person, pmf::v1::Person* out) {
  for (std::size_t i = 0; i < core::kNumKeypoints; ++i) {
    const core::Keypoint& keypoint = person.keypoints[i];
    pmf::v1::Keypoint* kp = out->add_keypoints();
    kp->set_name(std::string(core::KeypointName(static_cast<core::KeypointId>(i))));
    kp->set_x(keypoint.x);
    kp->set_y(keypoint.y);
    kp->set_score(keypoint.score);
  }
  ToProto(person.bbox, out->mutable_bbox());
  out->set_score(person.score);
}

pmf::v1::Posture ToProto(geometry::Posture posture) {
  switch (posture) {
    case geometry::Posture::kStanding:
      return pmf::v1::POSTURE_STANDING;
    case geometry::Posture::kSitting:
      return pmf::v1::POSTURE_SITTING;
    case geometry::Posture::kLying:
      return pmf::v1::POSTURE_LYING;
    case geometry::Posture::kUndefined:
      break;
  }
  return pmf::v1::POSTURE_UNDEFINED;
}

pmf::v1::Gesture ToProto(geometry::Gesture gesture) {
  switch (gesture) {
    case geometry::Gesture::kPointingLeft:
      return pmf::v1::GESTURE_POINTING_LEFT;
    case geometry::Gesture::kPointingRight:
      return pmf::v1::GESTURE_POINTING_RIGHT;
    case geometry::Gesture::kCall:
      return pmf::v1::GESTURE_CALL;
    case geometry::Gesture::kCrossed:
      return pmf::v1::GESTURE_CROSSED;
    case geometry::Gesture::kUndefined:
      break;
  }
  return pmf::v1::GESTURE_UNDEFINED;
}

pmf::v1::ColorFamily ToProto(color::ColorFamily family) {
  switch (family) {
    case color::ColorFamily::kPink:
      return pmf::v1::COLOR_FAMILY_PINK;
    case color::ColorFamily::kRed:
      return pmf::v1::COLOR_FAMILY_RED;
    case color::ColorFamily::kOrange:
      return pmf::v1::COLOR_FAMILY_ORANGE;
    case color::ColorFamily::kYellow:
      return pmf::v1::COLOR_FAMILY_YELLOW;
    case color::ColorFamily::kBrown:
      return pmf::v1::COLOR_FAMILY_BROWN;
    case color::ColorFamily::kGreen:
      return pmf::v1::COLOR_FAMILY_GREEN;
    case color::ColorFamily::kCyan:
      return pmf::v1::COLOR_FAMILY_CYAN;
    case color::ColorFamily::kBlue:
      return pmf::v1::COLOR_FAMILY_BLUE;
    case color::ColorFamily::kPurple:
      return pmf::v1::COLOR_FAMILY_PURPLE;
    case color::ColorFamily::kWhite:
      return pmf::v1::COLOR_FAMILY_WHITE;
    case color::ColorFamily::kGray:
      return pmf::v1::COLOR_FAMILY_GRAY;
    case color::ColorFamily::kBlack:
      return pmf::v1::COLOR_FAMILY_BLACK;
  }
  return pmf::v1::COLOR_FAMILY_UNSPECIFIED;
}

void ToProto(const social::Attention& attention, pmf::v1::Attention* out) {
  out->set_score(static_cast<float>(attention.score));
  out->set_attending(attention.attending);
  out->set_source(attention.source == social::AttentionSource::kFaceMesh
                      ? pmf::v1::ATTENTION_SOURCE_FACE_MESH
                      : pmf::v1::ATTENTION_SOURCE_KEYPOINTS);
  if (attention.head) {
    out->set_yaw_deg(static_cast<float>(attention.head->yaw_deg));
    out->set_pitch_deg(static_cast<float>(attention.head->pitch_deg));
    out->set_roll_deg(static_cast<float>(attention.head->roll_deg));
    out->set_off_camera_deg(static_cast<float>(attention.head->off_camera_deg));
  }
}

void ToProto(const pipeline::PersonAnalysis& person, pmf::v1::Person* out) {
  ToProto(person.body, out);
  if (person.position) ToProto(*person.position, out->mutable_position());
  if (person.posture) ToProto(*person.posture, out);
  if (person.arms) {
    out->set_left_arm(ToProto(person.arms->left_arm));
    out->set_right_arm(ToProto(person.arms->right_arm));
  }
  if (person.shirt) ToProto(*person.shirt, out->mutable_shirt());
  if (person.trousers) ToProto(*person.trousers, out->mutable_trousers());
  if (person.face) ToProto(*person.face, out->mutable_face());
  if (person.stature) out->set_height(static_cast<float>(person.stature->stature_m));
  if (person.attention) ToProto(*person.attention, out->mutable_attention());
  auto add_carried = [out](pmf::v1::Feature feature, double age_ms) {
    pmf::v1::CarriedResult* carried = out->add_carried();
    carried->set_feature(feature);
    carried->set_age_ms(age_ms);
  };
  if (person.face && person.face_age_ms) add_carried(pmf::v1::FEATURE_FACE, *person.face_age_ms);
  // A skipped second look (docs/speed.md): the keypoints are this frame's
  // whole-frame pass, not refined, and the posture is the last look's.
  // A far person carried from an earlier frame's tiles: keypoints and box
  // are that frame's (the older of the two when the look was skipped too).
  const std::optional<double> keypoints_age =
      std::max(person.second_look_age_ms, person.far_people_age_ms);
  if (keypoints_age) add_carried(pmf::v1::FEATURE_KEYPOINTS, *keypoints_age);
  if (keypoints_age && person.posture) add_carried(pmf::v1::FEATURE_POSTURE, *keypoints_age);
}

void ToProto(const pipeline::FaceResult& face, pmf::v1::Face* out) {
  ToProto(face.box, out->mutable_bbox());
  out->set_identity_id(face.identity_id);
  out->set_name(face.name);
  out->set_distance(face.distance);
  out->set_confidence(face.confidence);
  out->set_learned_now(face.learned_now);
}

void ToProto(const face_gallery::Identity& identity, pmf::v1::FaceIdentity* out) {
  out->set_identity_id(identity.id);
  out->set_name(identity.name);
  out->set_num_embeddings(identity.embeddings);
  out->set_auto_learned(identity.auto_learned);
  *out->mutable_created() =
      google::protobuf::util::TimeUtil::MillisecondsToTimestamp(identity.first_seen_ms);
  *out->mutable_last_seen() =
      google::protobuf::util::TimeUtil::MillisecondsToTimestamp(identity.last_seen_ms);
}

core::StatusOr<pipeline::AnalyzeOptions> OptionsFromRequest(
    const pmf::v1::AnalyzeRequest& request) {
  pipeline::AnalyzeOptions options;
  if (!request.features().empty()) {
    options.features = {.position = false,
                        .posture = false,
                        .gestures = false,
                        .clothing = false,
                        .face = false,
                        .social = false};
    for (const int feature : request.features()) {
      switch (feature) {
        case pmf::v1::FEATURE_POSITION:
          options.features.position = true;
          break;
        case pmf::v1::FEATURE_POSTURE:
          options.features.posture = true;
          break;
        case pmf::v1::FEATURE_GESTURES:
          options.features.gestures = true;
          break;
        case pmf::v1::FEATURE_FACE:
          options.features.face = true;
          break;
        case pmf::v1::FEATURE_CLOTHING:
          options.features.clothing = true;
          break;
        case pmf::v1::FEATURE_SOCIAL:
          options.features.social = true;
          break;
        // Keypoints always come; tracking is the stream's (analysis_rpcs.cc).
        default:
          break;
      }
    }
  }
  if (request.has_camera()) {
    options.horizontal_fov_deg = request.camera().horizontal_fov_deg();
    options.calibration_profile = request.camera().calibration_profile();
    options.camera_height_m = request.camera().height_m();
    options.camera_pitch_deg = request.camera().pitch_deg();
  }
  return options;
}

void ToProto(const pipeline::FrameAnalysis& analysis, pmf::v1::AnalyzeResponse* out) {
  for (const pipeline::PersonAnalysis& person : analysis.people) {
    ToProto(person, out->add_people());
  }
  FrameInfoToProto(analysis, out);
}

void FrameInfoToProto(const pipeline::FrameAnalysis& analysis, pmf::v1::AnalyzeResponse* out) {
  out->set_image_width(analysis.image_width);
  out->set_image_height(analysis.image_height);
  for (const pipeline::StageTiming& timing : analysis.timings) {
    pmf::v1::StageTiming* t = out->add_timings();
    t->set_stage(timing.stage);
    t->set_milliseconds(timing.milliseconds);
  }
  for (const auto& [name, version] : analysis.model_versions) {
    pmf::v1::ModelVersion* v = out->add_model_versions();
    v->set_name(name);
    v->set_version(version);
  }
}

}  // namespace pmf::server
