#include "server/track_convert.h"

#include <cmath>
#include <string>

#include <google/protobuf/util/time_util.h>

#include "absl/strings/str_cat.h"
#include "server/proto_convert.h"

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;
using server::ToProto;  // proto_convert's enum converters, read back by Inverse

pmf::v1::SocialEventKind ToProto(stream::SocialEventKind kind) {
  switch (kind) {
    case stream::SocialEventKind::kEnteredZone:
      return pmf::v1::SOCIAL_EVENT_ENTERED_ZONE;
    case stream::SocialEventKind::kLeftZone:
      return pmf::v1::SOCIAL_EVENT_LEFT_ZONE;
    case stream::SocialEventKind::kStartedWaving:
      return pmf::v1::SOCIAL_EVENT_STARTED_WAVING;
    case stream::SocialEventKind::kStoppedWaving:
      return pmf::v1::SOCIAL_EVENT_STOPPED_WAVING;
    case stream::SocialEventKind::kStartedLooking:
      return pmf::v1::SOCIAL_EVENT_STARTED_LOOKING;
    case stream::SocialEventKind::kStoppedLooking:
      return pmf::v1::SOCIAL_EVENT_STOPPED_LOOKING;
  }
  return pmf::v1::SOCIAL_EVENT_UNSPECIFIED;
}

// The domain value whose proto is `value`: read back through ToProto, so the
// two directions cannot disagree. nullopt when none has it.
template <typename Domain, std::size_t N>
std::optional<Domain> Inverse(int value, const Domain (&all)[N]) {
  for (const Domain candidate : all) {
    if (static_cast<int>(ToProto(candidate)) == value) return candidate;
  }
  return std::nullopt;
}

constexpr geometry::Posture kPostures[] = {geometry::Posture::kUndefined,
                                           geometry::Posture::kStanding,
                                           geometry::Posture::kSitting, geometry::Posture::kLying};
constexpr geometry::Gesture kGestures[] = {
    geometry::Gesture::kUndefined, geometry::Gesture::kPointingLeft,
    geometry::Gesture::kPointingRight, geometry::Gesture::kCall, geometry::Gesture::kCrossed};
constexpr color::ColorFamily kFamilies[] = {
    color::ColorFamily::kPink,   color::ColorFamily::kRed,   color::ColorFamily::kOrange,
    color::ColorFamily::kYellow, color::ColorFamily::kBrown, color::ColorFamily::kGreen,
    color::ColorFamily::kCyan,   color::ColorFamily::kBlue,  color::ColorFamily::kPurple,
    color::ColorFamily::kWhite,  color::ColorFamily::kGray,  color::ColorFamily::kBlack};

// Sets `*field` from a query's enum; false when `value` is unknown. The
// unspecified value (0) leaves the field unset: any person matches it.
template <typename Domain, std::size_t N>
bool Criterion(int value, const Domain (&all)[N], std::optional<Domain>* field) {
  if (value == 0) return true;
  *field = Inverse(value, all);
  return field->has_value();
}

}  // namespace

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

void ToProto(const stream::TrackedPerson& person, pmf::v1::Person* out) {
  ToProto(person.analysis, out);
  if (!person.track_id.empty()) {
    out->set_track_id(person.track_id);
    out->set_track_score(static_cast<float>(person.track_score));
  }
  if (person.height_m) out->set_height(static_cast<float>(*person.height_m));
  out->set_zone(person.zone);
  out->set_waving(person.waving);
  if (person.attention) ToProto(*person.attention, out->mutable_attention());
}

void ToProto(const stream::SocialEvent& event, pmf::v1::SocialEvent* out) {
  out->set_kind(ToProto(event.kind));
  out->set_track_id(event.track_id);
  out->set_zone(event.zone);
  *out->mutable_timestamp() = TimeUtil::MillisecondsToTimestamp(event.t_ms);
}

void ToProto(const stream::TrackedFrame& frame, pmf::v1::AnalyzeResponse* out) {
  for (const stream::TrackedPerson& person : frame.people) ToProto(person, out->add_people());
  for (const stream::SocialEvent& event : frame.events) ToProto(event, out->add_events());
}

void TrackToProto(const tracking::Track& track, std::string_view stream_id,
                  const stream::TrackedPerson* last_seen_as, double forget_score,
                  pmf::v1::TrackedPerson* out) {
  out->set_track_id(track.id);
  out->set_stream_id(std::string(stream_id));
  out->set_role(RoleToProto(track.role));
  if (last_seen_as != nullptr) ToProto(*last_seen_as, out->mutable_last_seen_as());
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

std::optional<stream::PersonQuery> QueryFromProto(const pmf::v1::FindPeopleRequest& request) {
  stream::PersonQuery query;
  if (!Criterion(request.posture(), kPostures, &query.posture) ||
      !Criterion(request.gesture(), kGestures, &query.gesture) ||
      !Criterion(request.shirt_color_family(), kFamilies, &query.shirt_family) ||
      !Criterion(request.trousers_color_family(), kFamilies, &query.trousers_family)) {
    return std::nullopt;
  }
  query.attending = request.attending();
  query.waving = request.waving();
  query.name = request.name();
  return query;
}

}  // namespace pmf::server
