// Random ids (face identities, tracks): RFC 4122 version 4 UUIDs.
#pragma once

#include <string>
#include <string_view>

namespace pmf::core {

// Lowercase hex, 8-4-4-4-12, version nibble 4, variant bits 10. Thread-safe.
std::string NewUuidV4();
// True for exactly that form: 36 characters, lowercase hex, version 4, RFC 4122 variant.
bool IsUuidV4(std::string_view s);

}  // namespace pmf::core
