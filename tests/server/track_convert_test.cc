// Tracked people, social events and FindPeople's query between the wire and
// a stream; roles both ways.
#include "server/track_convert.h"

#include <gtest/gtest.h>

#include <google/protobuf/util/time_util.h>

namespace pmf::server {
namespace {

using google::protobuf::util::TimeUtil;

TEST(RoleTest, RoundTripsAndRefusesUnspecified) {
  for (const auto role : {tracking::Role::kNone, tracking::Role::kOperator, tracking::Role::kVip}) {
    const auto back = RoleFromProto(RoleToProto(role));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, role);
  }
  EXPECT_EQ(RoleFromProto(pmf::v1::TRACK_ROLE_UNSPECIFIED).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(RoleFromProto(99).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TrackedPersonToProtoTest, AddsTheTrackAndTheSocialCuesToTheAnalysis) {
  stream::TrackedPerson person;
  person.analysis.stature.emplace();
  person.analysis.stature->stature_m = 1.60;
  person.analysis.attention = social::Attention{.score = 0.2, .attending = false};
  person.track_id = "track-1";
  person.track_score = 0.75;
  person.height_m = 1.72;  // the track's median, not this frame's 1.60
  person.zone = 2;
  person.waving = true;
  person.attention = social::Attention{.score = 0.8, .attending = true};  // smoothed
  pmf::v1::Person proto;
  ToProto(person, &proto);
  EXPECT_EQ(proto.track_id(), "track-1");
  EXPECT_FLOAT_EQ(proto.track_score(), 0.75f);
  EXPECT_FLOAT_EQ(proto.height(), 1.72f);
  EXPECT_EQ(proto.zone(), 2);
  EXPECT_TRUE(proto.waving());
  EXPECT_FLOAT_EQ(proto.attention().score(), 0.8f);
  EXPECT_TRUE(proto.attention().attending());
  EXPECT_EQ(proto.keypoints_size(), static_cast<int>(core::kNumKeypoints)) << "the analysis too";
}

TEST(TrackedPersonToProtoTest, AnUntrackedPersonHasNoTrackAndNoAttentionWhenNoneWasSeen) {
  pmf::v1::Person proto;
  ToProto(stream::TrackedPerson(), &proto);
  EXPECT_TRUE(proto.track_id().empty());
  EXPECT_FALSE(proto.has_attention());
  EXPECT_EQ(proto.height(), 0.0f);
}

TEST(SocialEventToProtoTest, CopiesKindTrackZoneAndTime) {
  const stream::SocialEvent event{stream::SocialEventKind::kStoppedWaving, "track-1", 3, 1500};
  pmf::v1::SocialEvent proto;
  ToProto(event, &proto);
  EXPECT_EQ(proto.kind(), pmf::v1::SOCIAL_EVENT_STOPPED_WAVING);
  EXPECT_EQ(proto.track_id(), "track-1");
  EXPECT_EQ(proto.zone(), 3);
  EXPECT_EQ(TimeUtil::TimestampToMilliseconds(proto.timestamp()), 1500);
}

TEST(QueryFromProtoTest, TakesEverySetFieldAndLeavesTheOthersOpen) {
  pmf::v1::FindPeopleRequest request;
  const auto open = QueryFromProto(request);
  ASSERT_TRUE(open.has_value());
  EXPECT_FALSE(open->posture || open->gesture || open->shirt_family || open->trousers_family);
  request.set_posture(pmf::v1::POSTURE_SITTING);
  request.set_gesture(pmf::v1::GESTURE_UNDEFINED);
  request.set_shirt_color_family(pmf::v1::COLOR_FAMILY_RED);
  request.set_trousers_color_family(pmf::v1::COLOR_FAMILY_BLACK);
  request.set_attending(true);
  request.set_waving(true);
  request.set_name("Ada");
  const auto query = QueryFromProto(request);
  ASSERT_TRUE(query.has_value());
  EXPECT_EQ(query->posture, geometry::Posture::kSitting);
  EXPECT_EQ(query->gesture, geometry::Gesture::kUndefined) << "computed, no gesture";
  EXPECT_EQ(query->shirt_family, color::ColorFamily::kRed);
  EXPECT_EQ(query->trousers_family, color::ColorFamily::kBlack);
  EXPECT_TRUE(query->attending);
  EXPECT_TRUE(query->waving);
  EXPECT_EQ(query->name, "Ada");
}

TEST(QueryFromProtoTest, AnUnknownEnumValueMatchesNobody) {
  pmf::v1::FindPeopleRequest request;
  request.set_posture(static_cast<pmf::v1::Posture>(99));
  EXPECT_FALSE(QueryFromProto(request).has_value());
  request = pmf::v1::FindPeopleRequest();
  request.set_shirt_color_family(static_cast<pmf::v1::ColorFamily>(99));
  EXPECT_FALSE(QueryFromProto(request).has_value());
}

}  // namespace
}  // namespace pmf::server
