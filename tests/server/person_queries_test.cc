// DescribePerson's sentence and FindPeople's matching on hand-built people.
#include "server/person_queries.h"

#include <gtest/gtest.h>

namespace pmf::server {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

void Wear(pmf::v1::Clothing* clothing, const char* name, pmf::v1::ColorFamily family) {
  pmf::v1::ClothingColor* color = clothing->add_colors();
  color->set_name(name);
  color->set_family(family);
}

pmf::v1::Person WomanOnTheLeft() {
  pmf::v1::Person person;
  Wear(person.mutable_shirt(), "red", pmf::v1::COLOR_FAMILY_RED);
  Wear(person.mutable_trousers(), "dark blue", pmf::v1::COLOR_FAMILY_BLUE);
  person.set_posture(pmf::v1::POSTURE_SITTING);
  person.mutable_position()->set_distance(2.3);
  person.mutable_position()->set_bearing(12.0 * kDegToRad);  // > 0 = robot's left
  return person;
}

TEST(DescribeInWordsTest, SaysWhatWasMeasured) {
  EXPECT_EQ(DescribeInWords(WomanOnTheLeft()),
            "a person in a red shirt and dark blue trousers, sitting, 2.3 metres ahead of me, "
            "slightly on my left");
}

TEST(DescribeInWordsTest, NamesAKnownFaceAndGestures) {
  pmf::v1::Person person = WomanOnTheLeft();
  person.mutable_face()->set_name("Ada");
  person.set_right_arm(pmf::v1::GESTURE_CALL);
  person.mutable_position()->set_bearing(-40.0 * kDegToRad);
  EXPECT_EQ(DescribeInWords(person),
            "Ada, in a red shirt and dark blue trousers, sitting, calling me, 2.3 metres away "
            "on my right");
}

TEST(DescribeInWordsTest, LeavesOutWhatIsUnknown) {
  EXPECT_EQ(DescribeInWords(pmf::v1::Person()), "a person");
  pmf::v1::Person person;
  person.set_posture(pmf::v1::POSTURE_STANDING);
  person.mutable_position()->set_distance(1.04);
  EXPECT_EQ(DescribeInWords(person), "a person, standing, 1.0 metres ahead of me");
}

TEST(DescribeInWordsTest, SaysTheSocialCuesAndTheRightArticle) {
  pmf::v1::Person person = WomanOnTheLeft();
  person.mutable_shirt()->mutable_colors(0)->set_name("olive drab");
  person.set_height(1.68f);
  person.set_waving(true);
  person.mutable_attention()->set_attending(true);
  EXPECT_EQ(DescribeInWords(person),
            "a person in an olive drab shirt and dark blue trousers, about 1.7 metres tall, "
            "sitting, waving, looking at me, 2.3 metres ahead of me, slightly on my left");
}

// The robot says the sentence: every side is the robot's ("my left" is
// bearing > 0, the image's left) and the robot is "me", never "you".
TEST(DescribeInWordsTest, SpeaksFromTheRobotsPointOfViewOnly) {
  struct Case {
    double bearing_deg;
    pmf::v1::Gesture gesture;
    const char* expected;
  };
  const Case cases[] = {
      {/*bearing_deg=*/40.0, pmf::v1::GESTURE_POINTING_LEFT,
       "pointing to my left, looking at me, 2.3 metres away on my left"},
      {/*bearing_deg=*/12.0, pmf::v1::GESTURE_POINTING_RIGHT,
       "pointing to my right, looking at me, 2.3 metres ahead of me, slightly on my left"},
      {/*bearing_deg=*/0.0, pmf::v1::GESTURE_CALL,
       "calling me, looking at me, 2.3 metres ahead of me"},
      {/*bearing_deg=*/-12.0, pmf::v1::GESTURE_CROSSED,
       "with arms crossed, looking at me, 2.3 metres ahead of me, slightly on my right"},
      {/*bearing_deg=*/-40.0, pmf::v1::GESTURE_UNSPECIFIED,
       "looking at me, 2.3 metres away on my right"},
  };
  for (const Case& c : cases) {
    pmf::v1::Person person;
    person.mutable_position()->set_distance(2.3);
    person.mutable_position()->set_bearing(c.bearing_deg * kDegToRad);
    person.set_left_arm(c.gesture);
    person.mutable_attention()->set_attending(true);
    const std::string sentence = DescribeInWords(person);
    EXPECT_EQ(sentence, std::string("a person, ") + c.expected) << c.bearing_deg << " deg";
    EXPECT_EQ(sentence.find("you"), std::string::npos) << sentence;
  }
}

TEST(MatchesQueryTest, AttendingAndWavingMustMatchWhenAsked) {
  pmf::v1::Person person = WomanOnTheLeft();
  pmf::v1::FindPeopleRequest query;
  query.set_attending(true);
  EXPECT_FALSE(MatchesQuery(query, person)) << "no attention computed";
  person.mutable_attention()->set_attending(true);
  EXPECT_TRUE(MatchesQuery(query, person));
  query.set_waving(true);
  EXPECT_FALSE(MatchesQuery(query, person));
  person.set_waving(true);
  EXPECT_TRUE(MatchesQuery(query, person));
}

TEST(MatchesQueryTest, EverySetFieldMustMatch) {
  const pmf::v1::Person person = WomanOnTheLeft();
  pmf::v1::FindPeopleRequest query;
  EXPECT_TRUE(MatchesQuery(query, person)) << "an empty query matches everyone";
  query.set_posture(pmf::v1::POSTURE_SITTING);
  query.set_shirt_color_family(pmf::v1::COLOR_FAMILY_RED);
  query.set_trousers_color_family(pmf::v1::COLOR_FAMILY_BLUE);
  EXPECT_TRUE(MatchesQuery(query, person));
  query.set_gesture(pmf::v1::GESTURE_POINTING_LEFT);
  EXPECT_FALSE(MatchesQuery(query, person));
  pmf::v1::Person pointing = person;
  pointing.set_left_arm(pmf::v1::GESTURE_POINTING_LEFT);
  EXPECT_TRUE(MatchesQuery(query, pointing));
  query.set_name("ada");
  EXPECT_FALSE(MatchesQuery(query, pointing)) << "no face, no name";
  pointing.mutable_face()->set_name("Ada");
  EXPECT_TRUE(MatchesQuery(query, pointing)) << "names match case-insensitively";
  query.set_shirt_color_family(pmf::v1::COLOR_FAMILY_GREEN);
  EXPECT_FALSE(MatchesQuery(query, pointing));
}

}  // namespace
}  // namespace pmf::server
