#include "pmf/geometry/distance_fusion.h"

#include <cmath>

namespace pmf::geometry {
namespace {

bool Valid(const DistanceEstimate& e) {
  return std::isfinite(e.distance_m) && e.distance_m > 0.0 && std::isfinite(e.sd_m) && e.sd_m > 0.0;
}

}  // namespace

std::optional<DistanceEstimate> FuseDistances(const DistanceEstimate& a, const DistanceEstimate& b,
                                              double gate_sd) {
  if (!Valid(a) || !Valid(b) || !(gate_sd > 0.0)) return std::nullopt;
  if (std::abs(a.distance_m - b.distance_m) > gate_sd * std::hypot(a.sd_m, b.sd_m)) {
    return std::nullopt;
  }
  const double wa = 1.0 / (a.sd_m * a.sd_m);
  const double wb = 1.0 / (b.sd_m * b.sd_m);
  return DistanceEstimate{(wa * a.distance_m + wb * b.distance_m) / (wa + wb),
                          1.0 / std::sqrt(wa + wb)};
}

}  // namespace pmf::geometry
