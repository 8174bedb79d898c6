#include "server/person_queries.h"

#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"

namespace pmf::server {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// The robot says the sentence, so every side and "me" is the robot's: "on my
// left" is bearing > 0, the image's left (README conventions).
// [deg] Within this of the optical axis a person is "ahead of me"; up to the
// wide limit "ahead of me, slightly on my left/right"; beyond, "away on my
// left/right". Pepper's camera sees +-28.6 deg, so "away on my left" is the
// image's edge.
constexpr double kAheadDeg = 8.0;
constexpr double kSlightlyDeg = 20.0;

std::string Dominant(const pmf::v1::Clothing& clothing) {
  return clothing.colors_size() > 0 ? clothing.colors(0).name() : "";
}

// "a" or "an" before a colour name ("an olive drab shirt").
std::string Article(const std::string& word) {
  return !word.empty() && std::string_view("aeiou").find(word.front()) != std::string_view::npos
             ? "an "
             : "a ";
}

std::string Clothes(const pmf::v1::Person& person) {
  const std::string shirt = person.has_shirt() ? Dominant(person.shirt()) : "";
  const std::string trousers = person.has_trousers() ? Dominant(person.trousers()) : "";
  if (!shirt.empty() && !trousers.empty()) {
    return "in " + Article(shirt) + shirt + " shirt and " + trousers + " trousers";
  }
  if (!shirt.empty()) return "in " + Article(shirt) + shirt + " shirt";
  if (!trousers.empty()) return "in " + trousers + " trousers";
  return "";
}

std::string PostureWord(pmf::v1::Posture posture) {
  switch (posture) {
    case pmf::v1::POSTURE_STANDING:
      return "standing";
    case pmf::v1::POSTURE_SITTING:
      return "sitting";
    case pmf::v1::POSTURE_LYING:
      return "lying down";
    default:
      return "";
  }
}

bool EitherArm(const pmf::v1::Person& person, pmf::v1::Gesture gesture) {
  return person.left_arm() == gesture || person.right_arm() == gesture;
}

// Pointing names the image side, which is the robot's side (README conventions).
std::string Gestures(const pmf::v1::Person& person) {
  if (EitherArm(person, pmf::v1::GESTURE_CALL)) return "calling me";
  if (EitherArm(person, pmf::v1::GESTURE_POINTING_LEFT)) return "pointing to my left";
  if (EitherArm(person, pmf::v1::GESTURE_POINTING_RIGHT)) return "pointing to my right";
  if (EitherArm(person, pmf::v1::GESTURE_CROSSED)) return "with arms crossed";
  return "";
}

std::string Where(const pmf::v1::Person& person) {
  if (!person.has_position() || !(person.position().distance() > 0.0)) return "";
  char metres[32];
  std::snprintf(metres, sizeof(metres), "%.1f metres", person.position().distance());
  const double bearing_deg = person.position().bearing() * kRadToDeg;
  const char* side = bearing_deg > 0 ? "left" : "right";  // bearing > 0 = robot's left
  const double off_axis = std::abs(bearing_deg);
  if (off_axis < kAheadDeg) return std::string(metres) + " ahead of me";
  if (off_axis < kSlightlyDeg) return std::string(metres) + " ahead of me, slightly on my " + side;
  return std::string(metres) + " away on my " + side;
}

// "about 1.7 metres tall": to a decimetre, what the estimate is good for.
std::string Height(const pmf::v1::Person& person) {
  if (!(person.height() > 0.0f)) return "";
  char words[40];
  std::snprintf(words, sizeof(words), "about %.1f metres tall", person.height());
  return words;
}

std::string Waving(const pmf::v1::Person& person) { return person.waving() ? "waving" : ""; }

std::string Attending(const pmf::v1::Person& person) {
  return person.has_attention() && person.attention().attending() ? "looking at me" : "";
}

int DominantFamily(const pmf::v1::Clothing& clothing) {
  return clothing.colors_size() > 0 ? clothing.colors(0).family()
                                    : pmf::v1::COLOR_FAMILY_UNSPECIFIED;
}

}  // namespace

std::string DescribeInWords(const pmf::v1::Person& person) {
  const std::string name = person.has_face() ? person.face().name() : "";
  const std::string clothes = Clothes(person);
  std::vector<std::string> parts;
  for (std::string part : {clothes, Height(person), PostureWord(person.posture()), Waving(person),
                           Gestures(person), Attending(person), Where(person)}) {
    if (!part.empty()) parts.push_back(std::move(part));
  }
  if (!name.empty()) {
    return parts.empty() ? name : name + ", " + absl::StrJoin(parts, ", ");
  }
  if (parts.empty()) return "a person";
  // "a person in a red shirt, sitting, ..." reads better without the first comma.
  const bool clothes_first = !clothes.empty();
  std::string sentence = "a person";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    sentence += (i == 0 && clothes_first) ? " " : ", ";
    sentence += parts[i];
  }
  return sentence;
}

bool MatchesQuery(const pmf::v1::FindPeopleRequest& query, const pmf::v1::Person& person) {
  if (query.posture() != pmf::v1::POSTURE_UNSPECIFIED && person.posture() != query.posture()) {
    return false;
  }
  if (query.gesture() != pmf::v1::GESTURE_UNSPECIFIED && !EitherArm(person, query.gesture())) {
    return false;
  }
  if (query.shirt_color_family() != pmf::v1::COLOR_FAMILY_UNSPECIFIED &&
      (!person.has_shirt() || DominantFamily(person.shirt()) != query.shirt_color_family())) {
    return false;
  }
  if (query.trousers_color_family() != pmf::v1::COLOR_FAMILY_UNSPECIFIED &&
      (!person.has_trousers() ||
       DominantFamily(person.trousers()) != query.trousers_color_family())) {
    return false;
  }
  if (query.attending() && !(person.has_attention() && person.attention().attending())) {
    return false;
  }
  if (query.waving() && !person.waving()) return false;
  if (!query.name().empty() &&
      (!person.has_face() || !absl::EqualsIgnoreCase(person.face().name(), query.name()))) {
    return false;
  }
  return true;
}

}  // namespace pmf::server
