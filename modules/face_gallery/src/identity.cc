#include "pmf/face_gallery/identity.h"

#include <cstdint>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace pmf::face_gallery {
namespace {

// Length of the UTF-8 sequence that starts with `lead`, 0 when `lead` cannot
// start one (a continuation byte, or 0xc0/0xc1/0xf5+ which only encode
// overlong or out-of-range values).
std::size_t SequenceLength(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xc2 && lead <= 0xdf) return 2;
  if (lead >= 0xe0 && lead <= 0xef) return 3;
  if (lead >= 0xf0 && lead <= 0xf4) return 4;
  return 0;
}

// Decodes the code point at `name[i]`; false for invalid UTF-8 (truncated,
// bad continuation, overlong, surrogate or above U+10FFFF).
bool DecodeCodePoint(std::string_view name, std::size_t& i, char32_t& code_point) {
  const auto lead = static_cast<unsigned char>(name[i]);
  const std::size_t length = SequenceLength(lead);
  if (length == 0 || i + length > name.size()) return false;
  constexpr char32_t kLeadMask[] = {0, 0x7f, 0x1f, 0x0f, 0x07};
  char32_t cp = lead & kLeadMask[length];
  for (std::size_t k = 1; k < length; ++k) {
    const auto c = static_cast<unsigned char>(name[i + k]);
    if ((c & 0xc0) != 0x80) return false;
    cp = (cp << 6) | (c & 0x3f);
  }
  constexpr char32_t kMinForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinForLength[length] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
  i += length;
  code_point = cp;
  return true;
}

// C0, DEL and C1 controls: a name is read aloud and printed on one line.
bool IsControl(char32_t cp) { return cp < 0x20 || (cp >= 0x7f && cp <= 0x9f); }

}  // namespace

core::Status ValidateName(std::string_view name) {
  if (name.empty()) return absl::InvalidArgumentError("face name is empty");
  if (name.size() > kMaxNameBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("face name is ", name.size(), " bytes long, at most ", kMaxNameBytes));
  }
  for (std::size_t i = 0; i < name.size();) {
    const std::size_t at = i;
    char32_t cp = 0;
    if (!DecodeCodePoint(name, i, cp)) {
      return absl::InvalidArgumentError(absl::StrCat("face name is not valid UTF-8 at byte ", at));
    }
    if (IsControl(cp)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face name has a control character (U+%04X) at byte %d",
                          static_cast<std::uint32_t>(cp), at));
    }
  }
  return absl::OkStatus();
}

}  // namespace pmf::face_gallery
