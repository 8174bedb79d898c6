#include "pmf/metrics/text_format.h"

#include <charconv>
#include <cmath>

namespace pmf::metrics {
namespace {

bool IsNameChar(char c, bool first, bool colon_allowed) {
  if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_') return true;
  if (c == ':') return colon_allowed;
  return !first && c >= '0' && c <= '9';
}

bool IsValidName(std::string_view name, bool colon_allowed) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (!IsNameChar(name[i], i == 0, colon_allowed)) return false;
  }
  return true;
}

}  // namespace

std::string FormatValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  // Shortest round-trip digits; 32 bytes hold any double's. Plain decimals
  // from 1e-4 on, as Prometheus' Go client writes them (le="0.0001", not
  // "1e-04"), exponents only for the very small and very large.
  char text[32];
  const double magnitude = std::fabs(value);
  const bool decimal = magnitude == 0 || (magnitude >= 1e-4 && magnitude < 1e15);
  const auto result =
      decimal ? std::to_chars(text, text + sizeof(text), value, std::chars_format::fixed)
              : std::to_chars(text, text + sizeof(text), value);
  return std::string(text, result.ptr);
}

std::string EscapeLabelValue(std::string_view value) {
  std::string escaped;
  escaped.reserve(value.size());
  for (const char c : value) {
    switch (c) {
      case '\\':
        escaped += "\\\\";
        break;
      case '"':
        escaped += "\\\"";
        break;
      case '\n':
        escaped += "\\n";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

std::string EscapeHelp(std::string_view help) {
  std::string escaped;
  escaped.reserve(help.size());
  for (const char c : help) {
    if (c == '\\') {
      escaped += "\\\\";
    } else if (c == '\n') {
      escaped += "\\n";
    } else {
      escaped += c;
    }
  }
  return escaped;
}

bool IsValidMetricName(std::string_view name) { return IsValidName(name, /*colon_allowed=*/true); }

bool IsValidLabelName(std::string_view name) {
  // Names starting with "__" are reserved for Prometheus' own use.
  return IsValidName(name, /*colon_allowed=*/false) && !name.starts_with("__");
}

}  // namespace pmf::metrics
