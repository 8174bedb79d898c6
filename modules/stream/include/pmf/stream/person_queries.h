// What FindPeople and DescribePerson say about a tracked person, from the
// track's latest description: only what was measured, nothing invented (no
// gender or age: no stage estimates them).
#pragma once

#include <optional>
#include <string>

#include "pmf/color/color_names.h"
#include "pmf/geometry/gesture.h"
#include "pmf/geometry/posture.h"
#include "pmf/stream/tracked_person.h"

namespace pmf::stream {

// Which tracked people to find; an unset field matches everyone.
struct PersonQuery {
  std::optional<geometry::Posture> posture;
  std::optional<geometry::Gesture> gesture;           // on either arm
  std::optional<color::ColorFamily> shirt_family;     // of the dominant shirt colour
  std::optional<color::ColorFamily> trousers_family;  // of the dominant trousers colour
  bool attending = false;  // true: only people attending (TrackedPerson::attention)
  bool waving = false;     // true: only people waving
  std::string name;        // the face's name, case-insensitive; empty = any
};

// One sentence a robot can say, from the robot's point of view, e.g. "Ada, in
// a dark blue shirt and black trousers, sitting, looking at me, 2.3 metres
// ahead of me, slightly on my left". Parts the person lacks are left out;
// with nothing known: "a person".
std::string DescribeInWords(const TrackedPerson& person);

// Every set field of `query` matches.
bool MatchesQuery(const PersonQuery& query, const TrackedPerson& person);

}  // namespace pmf::stream
