#include "pmf/color/color_family.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace pmf::color {
namespace {

TEST(ColorFamilyTest, TwelveDistinctNamesThatRoundTrip) {
  std::set<std::string> names;
  for (const ColorFamily family : AllColorFamilies()) {
    const std::string_view name = FamilyName(family);
    names.insert(std::string(name));
    ColorFamily parsed = ColorFamily::kPink;
    ASSERT_TRUE(FamilyFromName(name, &parsed)) << name;
    EXPECT_EQ(parsed, family);
  }
  EXPECT_EQ(names.size(), kNumColorFamilies);
  EXPECT_EQ(FamilyName(ColorFamily::kGray), "gray");
  EXPECT_EQ(FamilyName(ColorFamily::kBlack), "black");
}

TEST(ColorFamilyTest, UnknownNameIsRejected) {
  ColorFamily family = ColorFamily::kRed;
  EXPECT_FALSE(FamilyFromName("grey", &family));
  EXPECT_EQ(family, ColorFamily::kRed);
}

TEST(ColorFamilyTest, OnlyWhiteGrayAndBlackAreAchromatic) {
  int achromatic = 0;
  for (const ColorFamily family : AllColorFamilies()) achromatic += IsAchromatic(family) ? 1 : 0;
  EXPECT_EQ(achromatic, 3);
  EXPECT_TRUE(IsAchromatic(ColorFamily::kBlack));
  EXPECT_FALSE(IsAchromatic(ColorFamily::kBrown));
}

}  // namespace
}  // namespace pmf::color
