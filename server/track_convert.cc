#include "server/track_convert.h"

#include <cmath>
#include <string>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

std::optional<cv::Vec3b> DominantRgb(const pmf::v1::Clothing& clothing) {
  if (clothing.colors_size() == 0) return std::nullopt;
  const pmf::v1::Rgb& rgb = clothing.colors(0).rgb();
  auto channel = [](std::uint32_t v) { return static_cast<std::uint8_t>(v > 255 ? 255 : v); };
  return cv::Vec3b(channel(rgb.r()), channel(rgb.g()), channel(rgb.b()));
}

}  // namespace

tracking::Observation ObservationFromPerson(const pmf::v1::Person& person) {
  tracking::Observation observation;
  if (person.has_position() && std::isfinite(person.position().x()) &&
      std::isfinite(person.position().y())) {
    observation.position = Eigen::Vector2d(person.position().x(), person.position().y());
  }
  if (person.has_face() && !person.face().identity_id().empty()) {
    observation.face_label = person.face().identity_id();
    observation.face_confidence = person.face().confidence();
  }
  if (person.has_shirt()) observation.shirt_rgb = DominantRgb(person.shirt());
  if (person.has_trousers()) observation.trousers_rgb = DominantRgb(person.trousers());
  if (person.height() > 0.0f && std::isfinite(person.height())) {
    observation.stature_m = person.height();
  }
  return observation;
}

core::StatusOr<tracking::Role> RoleFromProto(int role) {
  switch (role) {
    case pmf::v1::TRACK_ROLE_NONE:
      return tracking::Role::kNone;
    case pmf::v1::TRACK_ROLE_OPERATOR:
      return tracking::Role::kOperator;
    case pmf::v1::TRACK_ROLE_VIP:
      return tracking::Role::kVip;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("role ", role, " is not TRACK_ROLE_NONE, _OPERATOR or _VIP"));
  }
}

pmf::v1::TrackRole RoleToProto(tracking::Role role) {
  switch (role) {
    case tracking::Role::kOperator:
      return pmf::v1::TRACK_ROLE_OPERATOR;
    case tracking::Role::kVip:
      return pmf::v1::TRACK_ROLE_VIP;
    case tracking::Role::kNone:
      break;
  }
  return pmf::v1::TRACK_ROLE_NONE;
}

void TrackToProto(const tracking::Track& track, std::string_view stream_id,
                  const pmf::v1::Person* last_seen_as, double forget_score,
                  pmf::v1::TrackedPerson* out) {
  out->set_track_id(track.id);
  out->set_stream_id(std::string(stream_id));
  out->set_role(RoleToProto(track.role));
  if (last_seen_as != nullptr) *out->mutable_last_seen_as() = *last_seen_as;
  *out->mutable_first_seen() = TimeUtil::MillisecondsToTimestamp(track.first_seen_ms);
  *out->mutable_last_seen() = TimeUtil::MillisecondsToTimestamp(track.last_seen_ms);
  out->set_weight(track.weight);
  // -infinity (log of a non-positive number) does not survive JSON; the
  // track is gone at the next frame anyway.
  out->set_forget_score(std::isfinite(forget_score) ? forget_score : -1.0);
  if (track.has_position) {
    out->mutable_filtered_position()->set_x(track.state(0));
    out->mutable_filtered_position()->set_y(track.state(1));
  }
}

}  // namespace pmf::server
