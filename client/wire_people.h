// Analyze's proto people as the drawing code's plain values, and the words
// the CLI prints for postures and gestures. Shared by `pmf analyze` and
// `pmf video`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "annotate.h"
#include "pmf/core/person.h"
#include "pmf/v1/people_service.pb.h"

namespace pmf::client {

// Keypoints by name back into the domain's fixed order; a name this client
// does not know is left out.
core::Person BodyFromWire(const pmf::v1::Person& wire);
// "standing", "sitting", "lying", "undefined"; "" when not computed.
std::string PostureWord(pmf::v1::Posture posture);
// "pointing_left", "pointing_right", "call", "crossed", "none" (the arm does
// nothing: GESTURE_UNDEFINED); "" when not computed.
std::string GestureWord(pmf::v1::Gesture gesture);
// "X,Y,W,H" [px] -> a box; nullopt unless four numbers with W, H > 0.
std::optional<pmf::v1::BoundingBox> ParseBox(const std::string& text);
// Every person of the response with what Analyze said about them.
std::vector<AnnotatedPerson> ToDomain(const pmf::v1::AnalyzeResponse& response);

}  // namespace pmf::client
