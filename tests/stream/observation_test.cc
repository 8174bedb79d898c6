// Observations from analysed people: what the tracker is given.
#include "pmf/stream/observation.h"

#include <gtest/gtest.h>

namespace pmf::stream {
namespace {

color::NamedColor Rgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  color::NamedColor color;
  color.rgb = cv::Vec3b(r, g, b);
  return color;
}

TEST(ObservationOfTest, TakesPositionFaceAndDominantColours) {
  pipeline::PersonAnalysis person;
  person.position.emplace();
  person.position->x = 2.0;
  person.position->y = -0.5;
  person.face.emplace();
  person.face->identity_id = "id-1";
  person.face->confidence = 0.4f;
  person.shirt.emplace();
  person.shirt->colors.push_back(Rgb(200, 10, 20));
  person.shirt->colors.push_back(Rgb(1, 0, 0));  // second colour: ignored
  const tracking::Observation observation = ObservationOf(person);
  ASSERT_TRUE(observation.position.has_value());
  EXPECT_DOUBLE_EQ(observation.position->x(), 2.0);
  EXPECT_DOUBLE_EQ(observation.position->y(), -0.5);
  EXPECT_EQ(observation.face_label, "id-1");
  EXPECT_FLOAT_EQ(observation.face_confidence, 0.4f);
  ASSERT_TRUE(observation.shirt_rgb.has_value());
  EXPECT_EQ(*observation.shirt_rgb, cv::Vec3b(200, 10, 20));
  EXPECT_FALSE(observation.trousers_rgb.has_value());
}

TEST(ObservationOfTest, MissingCuesStayMissing) {
  pipeline::PersonAnalysis person;
  person.face.emplace();   // a face box that matched nobody: no label
  person.shirt.emplace();  // a region without colours
  const tracking::Observation observation = ObservationOf(person);
  EXPECT_FALSE(observation.position.has_value());
  EXPECT_FALSE(observation.face_label.has_value());
  EXPECT_FALSE(observation.shirt_rgb.has_value());
}

TEST(ObservationOfTest, TakesAMeasuredHeightOnly) {
  pipeline::PersonAnalysis person;
  EXPECT_FALSE(ObservationOf(person).stature_m.has_value()) << "not measured";
  person.stature.emplace();
  person.stature->stature_m = 0.0;
  EXPECT_FALSE(ObservationOf(person).stature_m.has_value()) << "no height";
  person.stature->stature_m = 1.7;
  ASSERT_TRUE(ObservationOf(person).stature_m.has_value());
  EXPECT_FLOAT_EQ(static_cast<float>(*ObservationOf(person).stature_m), 1.7f);
}

}  // namespace
}  // namespace pmf::stream
