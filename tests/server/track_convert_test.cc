// Observations from analysed proto people; roles both ways.
#include "server/track_convert.h"

#include <gtest/gtest.h>

namespace pmf::server {
namespace {

TEST(ObservationFromPersonTest, TakesPositionFaceAndDominantColours) {
  pmf::v1::Person person;
  person.mutable_position()->set_x(2.0);
  person.mutable_position()->set_y(-0.5);
  person.mutable_face()->set_identity_id("id-1");
  person.mutable_face()->set_confidence(0.4f);
  pmf::v1::ClothingColor* shirt = person.mutable_shirt()->add_colors();
  shirt->mutable_rgb()->set_r(200);
  shirt->mutable_rgb()->set_g(10);
  shirt->mutable_rgb()->set_b(20);
  person.mutable_shirt()->add_colors()->mutable_rgb()->set_r(1);  // second colour: ignored
  const tracking::Observation observation = ObservationFromPerson(person);
  ASSERT_TRUE(observation.position.has_value());
  EXPECT_DOUBLE_EQ(observation.position->x(), 2.0);
  EXPECT_DOUBLE_EQ(observation.position->y(), -0.5);
  EXPECT_EQ(observation.face_label, "id-1");
  EXPECT_FLOAT_EQ(observation.face_confidence, 0.4f);
  ASSERT_TRUE(observation.shirt_rgb.has_value());
  EXPECT_EQ(*observation.shirt_rgb, cv::Vec3b(200, 10, 20));
  EXPECT_FALSE(observation.trousers_rgb.has_value());
}

TEST(ObservationFromPersonTest, MissingCuesStayMissing) {
  pmf::v1::Person person;
  person.mutable_face();   // a face box that matched nobody: no label
  person.mutable_shirt();  // a region without colours
  const tracking::Observation observation = ObservationFromPerson(person);
  EXPECT_FALSE(observation.position.has_value());
  EXPECT_FALSE(observation.face_label.has_value());
  EXPECT_FALSE(observation.shirt_rgb.has_value());
}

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

}  // namespace
}  // namespace pmf::server
