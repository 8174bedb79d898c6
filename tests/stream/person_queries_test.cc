// DescribePerson's sentence and FindPeople's matching on hand-built people.
#include "pmf/stream/person_queries.h"

#include <gtest/gtest.h>

namespace pmf::stream {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

void Wear(std::optional<color::ClothingColors>* clothing, const char* name,
          color::ColorFamily family) {
  if (!*clothing) clothing->emplace();
  color::NamedColor color;
  color.name = name;
  color.family = family;
  (*clothing)->colors.push_back(color);
}

void Place(TrackedPerson* person, double distance_m, double bearing_rad) {
  person->analysis.position.emplace();
  person->analysis.position->distance = distance_m;
  person->analysis.position->bearing = bearing_rad;
}

void Pose(TrackedPerson* person, geometry::Posture posture) {
  person->analysis.posture.emplace();
  person->analysis.posture->posture = posture;
}

void Arms(TrackedPerson* person, geometry::Gesture left, geometry::Gesture right) {
  person->analysis.arms = geometry::ArmGestures{.left_arm = left, .right_arm = right};
}

void Name(TrackedPerson* person, const char* name) {
  person->analysis.face.emplace();
  person->analysis.face->name = name;
}

void Attends(TrackedPerson* person) {
  person->attention = social::Attention{.score = 0.0, .attending = true};
}

TrackedPerson WomanOnTheLeft() {
  TrackedPerson person;
  Wear(&person.analysis.shirt, "red", color::ColorFamily::kRed);
  Wear(&person.analysis.trousers, "dark blue", color::ColorFamily::kBlue);
  Pose(&person, geometry::Posture::kSitting);
  Place(&person, 2.3, 12.0 * kDegToRad);  // > 0 = robot's left
  return person;
}

TEST(DescribeInWordsTest, SaysWhatWasMeasured) {
  EXPECT_EQ(DescribeInWords(WomanOnTheLeft()),
            "a person in a red shirt and dark blue trousers, sitting, 2.3 metres ahead of me, "
            "slightly on my left");
}

TEST(DescribeInWordsTest, NamesAKnownFaceAndGestures) {
  TrackedPerson person = WomanOnTheLeft();
  Name(&person, "Ada");
  Arms(&person, geometry::Gesture::kUndefined, geometry::Gesture::kCall);
  person.analysis.position->bearing = -40.0 * kDegToRad;
  EXPECT_EQ(DescribeInWords(person),
            "Ada, in a red shirt and dark blue trousers, sitting, calling me, 2.3 metres away "
            "on my right");
}

TEST(DescribeInWordsTest, LeavesOutWhatIsUnknown) {
  EXPECT_EQ(DescribeInWords(TrackedPerson()), "a person");
  TrackedPerson person;
  Pose(&person, geometry::Posture::kStanding);
  Place(&person, 1.04, 0.0);
  EXPECT_EQ(DescribeInWords(person), "a person, standing, 1.0 metres ahead of me");
}

TEST(DescribeInWordsTest, SaysTheSocialCuesAndTheRightArticle) {
  TrackedPerson person = WomanOnTheLeft();
  person.analysis.shirt->colors[0].name = "olive drab";
  person.height_m = 1.68;
  person.waving = true;
  Attends(&person);
  EXPECT_EQ(DescribeInWords(person),
            "a person in an olive drab shirt and dark blue trousers, about 1.7 metres tall, "
            "sitting, waving, looking at me, 2.3 metres ahead of me, slightly on my left");
}

// The robot says the sentence: every side is the robot's ("my left" is
// bearing > 0, the image's left) and the robot is "me", never "you".
TEST(DescribeInWordsTest, SpeaksFromTheRobotsPointOfViewOnly) {
  struct Case {
    double bearing_deg;
    std::optional<geometry::Gesture> gesture;  // unset: the gesture stage did not run
    const char* expected;
  };
  const Case cases[] = {
      {/*bearing_deg=*/40.0, geometry::Gesture::kPointingLeft,
       "pointing to my left, looking at me, 2.3 metres away on my left"},
      {/*bearing_deg=*/12.0, geometry::Gesture::kPointingRight,
       "pointing to my right, looking at me, 2.3 metres ahead of me, slightly on my left"},
      {/*bearing_deg=*/0.0, geometry::Gesture::kCall,
       "calling me, looking at me, 2.3 metres ahead of me"},
      {/*bearing_deg=*/-12.0, geometry::Gesture::kCrossed,
       "with arms crossed, looking at me, 2.3 metres ahead of me, slightly on my right"},
      {/*bearing_deg=*/-40.0, std::nullopt, "looking at me, 2.3 metres away on my right"},
  };
  for (const Case& c : cases) {
    TrackedPerson person;
    Place(&person, 2.3, c.bearing_deg * kDegToRad);
    if (c.gesture) Arms(&person, *c.gesture, geometry::Gesture::kUndefined);
    Attends(&person);
    const std::string sentence = DescribeInWords(person);
    EXPECT_EQ(sentence, std::string("a person, ") + c.expected) << c.bearing_deg << " deg";
    EXPECT_EQ(sentence.find("you"), std::string::npos) << sentence;
  }
}

TEST(MatchesQueryTest, AttendingAndWavingMustMatchWhenAsked) {
  TrackedPerson person = WomanOnTheLeft();
  PersonQuery query;
  query.attending = true;
  EXPECT_FALSE(MatchesQuery(query, person)) << "no attention computed";
  Attends(&person);
  EXPECT_TRUE(MatchesQuery(query, person));
  query.waving = true;
  EXPECT_FALSE(MatchesQuery(query, person));
  person.waving = true;
  EXPECT_TRUE(MatchesQuery(query, person));
}

TEST(MatchesQueryTest, EverySetFieldMustMatch) {
  const TrackedPerson person = WomanOnTheLeft();
  PersonQuery query;
  EXPECT_TRUE(MatchesQuery(query, person)) << "an empty query matches everyone";
  query.posture = geometry::Posture::kSitting;
  query.shirt_family = color::ColorFamily::kRed;
  query.trousers_family = color::ColorFamily::kBlue;
  EXPECT_TRUE(MatchesQuery(query, person));
  query.gesture = geometry::Gesture::kPointingLeft;
  EXPECT_FALSE(MatchesQuery(query, person));
  TrackedPerson pointing = person;
  Arms(&pointing, geometry::Gesture::kPointingLeft, geometry::Gesture::kUndefined);
  EXPECT_TRUE(MatchesQuery(query, pointing));
  query.name = "ada";
  EXPECT_FALSE(MatchesQuery(query, pointing)) << "no face, no name";
  Name(&pointing, "Ada");
  EXPECT_TRUE(MatchesQuery(query, pointing)) << "names match case-insensitively";
  query.shirt_family = color::ColorFamily::kGreen;
  EXPECT_FALSE(MatchesQuery(query, pointing));
}

}  // namespace
}  // namespace pmf::stream
