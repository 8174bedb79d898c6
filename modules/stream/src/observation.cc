#include "pmf/stream/observation.h"

#include <cmath>

namespace pmf::stream {
namespace {

std::optional<cv::Vec3b> DominantRgb(const std::optional<color::ClothingColors>& clothing) {
  if (!clothing || clothing->colors.empty()) return std::nullopt;
  return clothing->colors.front().rgb;
}

}  // namespace

tracking::Observation ObservationOf(const pipeline::PersonAnalysis& person) {
  tracking::Observation observation;
  if (person.position && std::isfinite(person.position->x) && std::isfinite(person.position->y)) {
    observation.position = Eigen::Vector2d(person.position->x, person.position->y);
  }
  if (person.face && !person.face->identity_id.empty()) {
    observation.face_label = person.face->identity_id;
    observation.face_confidence = person.face->confidence;
  }
  observation.shirt_rgb = DominantRgb(person.shirt);
  observation.trousers_rgb = DominantRgb(person.trousers);
  if (person.stature) {
    // At the precision a frame's height is reported (Person.height is a
    // float), so a track's median lies among the heights its frames showed.
    const float stature_m = static_cast<float>(person.stature->stature_m);
    if (stature_m > 0.0f && std::isfinite(stature_m)) observation.stature_m = stature_m;
  }
  return observation;
}

}  // namespace pmf::stream
