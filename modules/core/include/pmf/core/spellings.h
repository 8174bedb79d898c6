// An enum's spellings, as a table kept next to the enum:
//   static constexpr std::array<std::pair<Backend, std::string_view>, 2> kBackendNames{...};
// read both ways by its Parse/Name functions and by the config file
// (pmf/config/config_fields.h), so a spelling is written once.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace pmf::core {

template <class Enum, std::size_t N>
using Spellings = std::array<std::pair<Enum, std::string_view>, N>;

// The value spelled `spelling`; nullopt when the table has no such spelling.
template <class Enum, std::size_t N>
std::optional<Enum> FromSpelling(const Spellings<Enum, N>& names, std::string_view spelling) {
  for (const auto& [value, name] : names) {
    if (name == spelling) return value;
  }
  return std::nullopt;
}

// The spelling of `value`; `absent` when the table lacks it.
template <class Enum, std::size_t N>
std::string_view SpellingOf(const Spellings<Enum, N>& names, Enum value,
                            std::string_view absent = {}) {
  for (const auto& [option, name] : names) {
    if (option == value) return name;
  }
  return absent;
}

}  // namespace pmf::core
