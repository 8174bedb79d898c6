#include "pmf/stream/person_queries.h"

#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"

namespace pmf::stream {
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

const color::NamedColor* Dominant(const std::optional<color::ClothingColors>& clothing) {
  return clothing && !clothing->colors.empty() ? &clothing->colors.front() : nullptr;
}

std::string DominantName(const std::optional<color::ClothingColors>& clothing) {
  const color::NamedColor* dominant = Dominant(clothing);
  return dominant != nullptr ? dominant->name : "";
}

// "a" or "an" before a colour name ("an olive drab shirt").
std::string Article(const std::string& word) {
  return !word.empty() && std::string_view("aeiou").find(word.front()) != std::string_view::npos
             ? "an "
             : "a ";
}

std::string Clothes(const pipeline::PersonAnalysis& person) {
  const std::string shirt = DominantName(person.shirt);
  const std::string trousers = DominantName(person.trousers);
  if (!shirt.empty() && !trousers.empty()) {
    return "in " + Article(shirt) + shirt + " shirt and " + trousers + " trousers";
  }
  if (!shirt.empty()) return "in " + Article(shirt) + shirt + " shirt";
  if (!trousers.empty()) return "in " + trousers + " trousers";
  return "";
}

std::string PostureWord(const pipeline::PersonAnalysis& person) {
  if (!person.posture) return "";
  switch (person.posture->posture) {
    case geometry::Posture::kStanding:
      return "standing";
    case geometry::Posture::kSitting:
      return "sitting";
    case geometry::Posture::kLying:
      return "lying down";
    case geometry::Posture::kUndefined:
      break;
  }
  return "";
}

bool EitherArm(const pipeline::PersonAnalysis& person, geometry::Gesture gesture) {
  return person.arms && (person.arms->left_arm == gesture || person.arms->right_arm == gesture);
}

// Pointing names the image side, which is the robot's side (README conventions).
std::string Gestures(const pipeline::PersonAnalysis& person) {
  if (EitherArm(person, geometry::Gesture::kCall)) return "calling me";
  if (EitherArm(person, geometry::Gesture::kPointingLeft)) return "pointing to my left";
  if (EitherArm(person, geometry::Gesture::kPointingRight)) return "pointing to my right";
  if (EitherArm(person, geometry::Gesture::kCrossed)) return "with arms crossed";
  return "";
}

std::string Where(const pipeline::PersonAnalysis& person) {
  if (!person.position || !(person.position->distance > 0.0)) return "";
  char metres[32];
  std::snprintf(metres, sizeof(metres), "%.1f metres", person.position->distance);
  const double bearing_deg = person.position->bearing * kRadToDeg;
  const char* side = bearing_deg > 0 ? "left" : "right";  // bearing > 0 = robot's left
  const double off_axis = std::abs(bearing_deg);
  if (off_axis < kAheadDeg) return std::string(metres) + " ahead of me";
  if (off_axis < kSlightlyDeg) return std::string(metres) + " ahead of me, slightly on my " + side;
  return std::string(metres) + " away on my " + side;
}

// "about 1.7 metres tall": to a decimetre, what the estimate is good for.
std::string Height(const TrackedPerson& person) {
  if (!person.height_m) return "";
  // Rounded as the reported height is (Person.height is a float), so the
  // sentence never says another decimetre than the number a client sees.
  const float height_m = static_cast<float>(*person.height_m);
  if (!(height_m > 0.0f)) return "";
  char words[40];
  std::snprintf(words, sizeof(words), "about %.1f metres tall", height_m);
  return words;
}

bool Attending(const TrackedPerson& person) {
  return person.attention && person.attention->attending;
}

bool FamilyIs(const std::optional<color::ClothingColors>& clothing, color::ColorFamily family) {
  const color::NamedColor* dominant = Dominant(clothing);
  return dominant != nullptr && dominant->family == family;
}

}  // namespace

std::string DescribeInWords(const TrackedPerson& person) {
  const pipeline::PersonAnalysis& seen = person.analysis;
  const std::string name = seen.face ? seen.face->name : "";
  const std::string clothes = Clothes(seen);
  std::vector<std::string> parts;
  for (std::string part :
       {clothes, Height(person), PostureWord(seen), std::string(person.waving ? "waving" : ""),
        Gestures(seen), std::string(Attending(person) ? "looking at me" : ""), Where(seen)}) {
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

bool MatchesQuery(const PersonQuery& query, const TrackedPerson& person) {
  const pipeline::PersonAnalysis& seen = person.analysis;
  if (query.posture && !(seen.posture && seen.posture->posture == *query.posture)) return false;
  if (query.gesture && !EitherArm(seen, *query.gesture)) return false;
  if (query.shirt_family && !FamilyIs(seen.shirt, *query.shirt_family)) return false;
  if (query.trousers_family && !FamilyIs(seen.trousers, *query.trousers_family)) return false;
  if (query.attending && !Attending(person)) return false;
  if (query.waving && !person.waving) return false;
  if (!query.name.empty() && !(seen.face && absl::EqualsIgnoreCase(seen.face->name, query.name))) {
    return false;
  }
  return true;
}

}  // namespace pmf::stream
