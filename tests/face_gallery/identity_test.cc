#include "pmf/face_gallery/identity.h"

#include <string>

#include <gtest/gtest.h>

namespace pmf::face_gallery {
namespace {

TEST(ValidateNameTest, AcceptsOrdinaryNames) {
  EXPECT_TRUE(ValidateName("Alice").ok());
  EXPECT_TRUE(ValidateName("Jean-Pierre O'Neil").ok());
  EXPECT_TRUE(ValidateName("Zo\xc3\xab").ok());                // Zoë
  EXPECT_TRUE(ValidateName("\xe6\x9d\x8e\xe9\x9b\xb7").ok());  // 李雷
  EXPECT_TRUE(ValidateName("\xf0\x9f\x98\x80").ok());          // U+1F600
  EXPECT_TRUE(ValidateName(std::string(kMaxNameBytes, 'a')).ok());
}

TEST(ValidateNameTest, RejectsEmptyAndOverlong) {
  EXPECT_EQ(ValidateName("").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateName(std::string(kMaxNameBytes + 1, 'a')).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ValidateNameTest, RejectsControlCharacters) {
  for (const std::string& name :
       {std::string("a\nb"), std::string("tab\there"), std::string("nul\0x", 5),
        std::string("del\x7f"), std::string("c1 \xc2\x85")}) {
    EXPECT_EQ(ValidateName(name).code(), absl::StatusCode::kInvalidArgument) << name;
  }
  EXPECT_NE(ValidateName("a\nb").message().find("U+000A"), std::string_view::npos)
      << ValidateName("a\nb");
}

TEST(ValidateNameTest, RejectsInvalidUtf8) {
  for (const char* name :
       {"\xff", "\xc0\xaf" /* overlong '/' */, "\xed\xa0\x80" /* surrogate */,
        "\xe2\x82" /* truncated */, "\x80", "\xf4\x90\x80\x80" /* > U+10FFFF */}) {
    EXPECT_EQ(ValidateName(name).code(), absl::StatusCode::kInvalidArgument) << name;
  }
}

}  // namespace
}  // namespace pmf::face_gallery
