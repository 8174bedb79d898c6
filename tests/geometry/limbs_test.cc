#include "pmf/geometry/limbs.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace pmf::geometry {
namespace {

using core::KeypointId;

TEST(LimbsTest, NamesRoundTripAndAreUnique) {
  std::set<std::string> names;
  for (Limb limb : AllLimbs()) {
    Limb back;
    ASSERT_TRUE(LimbFromName(LimbName(limb), &back)) << LimbName(limb);
    EXPECT_EQ(back, limb);
    names.insert(std::string(LimbName(limb)));
  }
  EXPECT_EQ(names.size(), kNumLimbs);
  Limb unused;
  EXPECT_FALSE(LimbFromName("R_Flank", &unused));
  EXPECT_FALSE(LimbFromName("", &unused));
}

TEST(LimbsTest, EndsFollowTheOriginalLimbs) {
  EXPECT_EQ(EndsOf(Limb::kRightFlank).from, KeypointId::kNeck);
  EXPECT_EQ(EndsOf(Limb::kRightFlank).to, KeypointId::kRightHip);
  EXPECT_EQ(EndsOf(Limb::kLeftShoulder).to, KeypointId::kLeftShoulder);
  EXPECT_EQ(EndsOf(Limb::kLeftEyeToEar).from, KeypointId::kLeftEye);
  EXPECT_EQ(EndsOf(Limb::kLeftEyeToEar).to, KeypointId::kLeftEar);
}

TEST(LimbsTest, OnlyNoseEyeAndEyeEarAreFaceLimbs) {
  int face = 0;
  for (Limb limb : AllLimbs()) face += IsFaceLimb(limb) ? 1 : 0;
  EXPECT_EQ(face, 4);
  EXPECT_TRUE(IsFaceLimb(Limb::kRightNoseToEye));
  EXPECT_FALSE(IsFaceLimb(Limb::kNeckToNose));
}

TEST(LimbsTest, LengthNeedsBothEndsAboveTheThreshold) {
  core::Person person;
  person.at(KeypointId::kRightHip) = {/*x=*/100.0f, /*y=*/200.0f, /*score=*/0.9f};
  person.at(KeypointId::kRightKnee) = {/*x=*/130.0f, /*y=*/240.0f, /*score=*/0.9f};
  const auto length = LimbLength(person, Limb::kRightThigh, kDefaultMinKeypointScore);
  ASSERT_TRUE(length.has_value());
  EXPECT_NEAR(*length, 50.0f, 1e-4);               // 30-40-50
  person.at(KeypointId::kRightKnee).score = 0.1f;  // "> 0.1" counts, 0.1 does not
  EXPECT_FALSE(LimbLength(person, Limb::kRightThigh, kDefaultMinKeypointScore).has_value());
}

}  // namespace
}  // namespace pmf::geometry
