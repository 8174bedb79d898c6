// The range checks config structs' Validate() share. Messages name the
// owner and the member, as a config file's reader shows them:
// "tracker color_scale_de must be > 0, got -1".
#pragma once

#include <string_view>

#include "pmf/core/status.h"

namespace pmf::core {

// INVALID_ARGUMENT unless `value` is finite and > 0.
Status CheckPositive(std::string_view owner, std::string_view name, double value);
// INVALID_ARGUMENT unless `value` is finite and >= 0.
Status CheckNonNegative(std::string_view owner, std::string_view name, double value);

}  // namespace pmf::core
