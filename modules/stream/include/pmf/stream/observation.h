// What the tracker is given of an analysed person.
#pragma once

#include "pmf/pipeline/pipeline.h"
#include "pmf/tracking/tracker.h"

namespace pmf::stream {

// Position (robot frame) when the position stage ran, the face identity when
// one matched, the dominant shirt / trousers colours when seen, the body
// height when measured.
tracking::Observation ObservationOf(const pipeline::PersonAnalysis& person);

}  // namespace pmf::stream
