// What one tracker Update costs: a frame's observations against a crowd of
// live tracks (the target: 20 observations x 200 tracks <= 1 ms).
#pragma once

#include "bench_stats.h"

namespace pmf::bench {

// [ms] per Tracker::Update (default config, greedy) of `observations`
// people, all of them tracked, against `live_tracks` tracks with full colour
// FIFOs, some with faces, on synthetic people standing 1.5 m apart; `runs`
// frames at 10 Hz, each frame seeing the next `observations` people in turn
// so that the track count stays at `live_tracks`.
Summary TimeTrackerUpdate(int observations, int live_tracks, int runs);

}  // namespace pmf::bench
