// What FindPeople and DescribePerson say about a tracked person, from the
// latest proto Person of the track: only what was measured, nothing invented
// (no gender or age: no stage estimates them).
#pragma once

#include <string>

#include "pmf/v1/people.pb.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::server {

// One sentence a robot can say, from the robot's point of view, e.g. "Ada, in
// a dark blue shirt and black trousers, sitting, looking at me, 2.3 metres
// ahead of me, slightly on my left". Parts the person lacks are left out;
// with nothing known: "a person".
std::string DescribeInWords(const pmf::v1::Person& person);

// Every set field of `query` matches (posture; gesture on either arm; the
// dominant shirt / trousers colour family; the face name, case-insensitive).
bool MatchesQuery(const pmf::v1::FindPeopleRequest& query, const pmf::v1::Person& person);

}  // namespace pmf::server
