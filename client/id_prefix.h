// Ids typed by hand: a UUID is 36 characters, so `pmf faces forget 3f2b` and
// `pmf target delete 9c` accept any unique prefix of an id the server lists.
#pragma once

#include <string>
#include <vector>

namespace pmf::client {

struct ResolvedId {
  std::string id;     // the full id; `given` itself when nothing starts with it
  std::string error;  // non-empty when `given` is the prefix of several ids
};

// An exact match wins; else the one id starting with `given`. No match leaves
// `given` as it is, so the server answers NOT_FOUND in its own words.
// `what` names the ids in the error: "identities", "models".
inline ResolvedId ResolveIdPrefix(const std::string& given, const std::vector<std::string>& ids,
                                  const std::string& what) {
  if (given.empty()) return {given, ""};
  std::vector<std::string> matches;
  for (const std::string& id : ids) {
    if (id == given) return {id, ""};
    if (id.rfind(given, 0) == 0) matches.push_back(id);
  }
  if (matches.empty()) return {given, ""};
  if (matches.size() == 1) return {matches.front(), ""};
  std::string error =
      "'" + given + "' is the start of " + std::to_string(matches.size()) + " " + what + ":";
  for (const std::string& id : matches) error += " " + id;
  return {"", error + "; give more of the id"};
}

}  // namespace pmf::client
