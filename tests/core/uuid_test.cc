#include "pmf/core/uuid.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace pmf::core {
namespace {

TEST(UuidTest, NewIdsAreVersion4) {
  const std::string id = NewUuidV4();
  EXPECT_EQ(id.size(), 36u);
  EXPECT_TRUE(IsUuidV4(id)) << id;
  EXPECT_EQ(id[14], '4') << id;
}

TEST(UuidTest, NewIdsDiffer) {
  std::set<std::string> ids;
  constexpr int kIds = 10000;
  for (int i = 0; i < kIds; ++i) ids.insert(NewUuidV4());
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(kIds));
}

TEST(UuidTest, IsUuidV4RejectsOtherForms) {
  EXPECT_TRUE(IsUuidV4("123e4567-e89b-42d3-a456-426614174000"));
  EXPECT_FALSE(IsUuidV4("123E4567-E89B-42D3-A456-426614174000"));  // uppercase
  EXPECT_FALSE(IsUuidV4("123e4567-e89b-12d3-a456-426614174000"));  // version 1
  EXPECT_FALSE(IsUuidV4("123e4567-e89b-42d3-c456-426614174000"));  // variant 110
  EXPECT_FALSE(IsUuidV4("123e4567e89b42d3a456426614174000"));      // no dashes
  EXPECT_FALSE(IsUuidV4(""));
}

}  // namespace
}  // namespace pmf::core
