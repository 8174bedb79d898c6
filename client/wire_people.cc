#include "wire_people.h"

#include <cstdio>
#include <optional>

#include "absl/strings/str_cat.h"

namespace pmf::client {

// The wire's keypoint names back to the domain's fixed order; a name this
// client does not know is left out of the drawing.
core::Person BodyFromWire(const pmf::v1::Person& wire) {
  core::Person person;
  person.score = wire.score();
  person.bbox = {wire.bbox().x(), wire.bbox().y(), wire.bbox().width(), wire.bbox().height()};
  for (const pmf::v1::Keypoint& keypoint : wire.keypoints()) {
    core::KeypointId id;
    if (!core::KeypointFromName(keypoint.name(), &id)) continue;
    person.at(id) = {keypoint.x(), keypoint.y(), keypoint.score()};
  }
  return person;
}

std::string PostureWord(pmf::v1::Posture posture) {
  switch (posture) {
    case pmf::v1::POSTURE_STANDING:
      return "standing";
    case pmf::v1::POSTURE_SITTING:
      return "sitting";
    case pmf::v1::POSTURE_LYING:
      return "lying";
    case pmf::v1::POSTURE_UNDEFINED:
      return "undefined";
    default:
      return "";
  }
}

std::string GestureWord(pmf::v1::Gesture gesture) {
  switch (gesture) {
    case pmf::v1::GESTURE_POINTING_LEFT:
      return "pointing_left";
    case pmf::v1::GESTURE_POINTING_RIGHT:
      return "pointing_right";
    case pmf::v1::GESTURE_CALL:
      return "call";
    case pmf::v1::GESTURE_CROSSED:
      return "crossed";
    case pmf::v1::GESTURE_UNDEFINED:
      return "none";
    default:
      return "";
  }
}

std::optional<pmf::v1::BoundingBox> ParseBox(const std::string& text) {
  float x, y, w, h;
  char tail;
  if (std::sscanf(text.c_str(), "%f,%f,%f,%f%c", &x, &y, &w, &h, &tail) != 4 || !(w > 0) ||
      !(h > 0)) {
    return std::nullopt;
  }
  pmf::v1::BoundingBox box;
  box.set_x(x);
  box.set_y(y);
  box.set_width(w);
  box.set_height(h);
  return box;
}

namespace {

std::optional<ClothingOverlay> ClothingFromWire(const pmf::v1::Person& wire, bool shirt) {
  if (shirt ? !wire.has_shirt() : !wire.has_trousers()) return std::nullopt;
  const pmf::v1::Clothing& clothing = shirt ? wire.shirt() : wire.trousers();
  ClothingOverlay overlay;
  overlay.roi = {clothing.roi().x(), clothing.roi().y(), clothing.roi().width(),
                 clothing.roi().height()};
  for (const pmf::v1::ClothingColor& color : clothing.colors()) {
    overlay.swatches.emplace_back(color.rgb().b(), color.rgb().g(), color.rgb().r());
  }
  return overlay;
}

// "Ada"; "?8d4b" for an unnamed identity (the start of its id); "" when the
// face matched nobody or there is none.
std::string FaceTag(const pmf::v1::Person& wire) {
  if (!wire.has_face() || wire.face().identity_id().empty()) return "";
  if (!wire.face().name().empty()) return wire.face().name();
  // StrCat: `"?" + std::string` draws GCC 12's false -Wrestrict (bug 105329).
  return absl::StrCat("?", wire.face().identity_id().substr(0, 4));
}

}  // namespace

std::vector<AnnotatedPerson> ToDomain(const pmf::v1::AnalyzeResponse& response) {
  std::vector<AnnotatedPerson> people;
  people.reserve(static_cast<std::size_t>(response.people_size()));
  for (const pmf::v1::Person& wire : response.people()) {
    AnnotatedPerson person;
    person.body = BodyFromWire(wire);
    person.facts.posture = PostureWord(wire.posture());
    if (wire.has_position()) person.facts.distance_m = wire.position().distance();
    if (wire.height() > 0.0f) person.facts.height_m = wire.height();
    person.facts.attending = wire.has_attention() && wire.attention().attending();
    person.facts.waving = wire.waving();
    person.facts.zone = wire.zone();
    person.facts.left_arm = GestureWord(wire.left_arm());
    person.facts.right_arm = GestureWord(wire.right_arm());
    person.facts.shirt = ClothingFromWire(wire, /*shirt=*/true);
    person.facts.trousers = ClothingFromWire(wire, /*shirt=*/false);
    person.facts.track_id = wire.track_id();
    person.facts.face = FaceTag(wire);
    people.push_back(std::move(person));
  }
  return people;
}

}  // namespace pmf::client
