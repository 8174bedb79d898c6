// One person the face gallery knows: a value type shared by the gallery and
// its SQLite store.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pmf/core/status.h"

namespace pmf::face_gallery {

struct Identity {
  std::string id;                  // generated UUID v4 (lowercase hex, 8-4-4-4-12)
  std::string name;                // empty = not named (learned automatically)
  std::int64_t first_seen_ms = 0;  // [ms] Unix epoch
  std::int64_t last_seen_ms = 0;   // [ms] Unix epoch
  int embeddings = 0;              // stored embeddings
  // How the identity was created: true = from an unknown face (Observe with
  // auto-learn), false = by Learn. Naming it later does not change this; an
  // empty `name` is what says it is still unnamed.
  bool auto_learned = false;
};

// [bytes] A robot says the name and shows it; 128 bytes of UTF-8 is a long
// full name (and keeps a bad client from storing megabytes per identity).
inline constexpr std::size_t kMaxNameBytes = 128;

// InvalidArgument for an empty name, one longer than kMaxNameBytes, invalid
// UTF-8 (protobuf string fields must be valid UTF-8) or a control character.
core::Status ValidateName(std::string_view name);

}  // namespace pmf::face_gallery
