#include "pmf/core/config_checks.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"

namespace pmf::core {

Status CheckPositive(std::string_view owner, std::string_view name, double value) {
  if (std::isfinite(value) && value > 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(std::string(owner), " ", std::string(name), " must be > 0, got ", value));
}

Status CheckNonNegative(std::string_view owner, std::string_view name, double value) {
  if (std::isfinite(value) && value >= 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(std::string(owner), " ", std::string(name), " must be >= 0, got ", value));
}

}  // namespace pmf::core
