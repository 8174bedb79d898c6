// What a stream adds per tracked person for the social cues: the zone with
// hysteresis, waving over the track's recent frames and the attention
// smoothed over the track (stream/social_events.h), on top of the per-frame
// height and attention that person_stages.h times.
#pragma once

#include "bench_stats.h"

namespace pmf::bench {

// [ms] per person per frame of SocialEvents::Observe (default config) for
// `people` tracks at 10 Hz, after 3 s of frames so each track holds a full
// waving window (2 s) and attention window: projected average adults at 1-3 m,
// every other one with a hand held up (IsWaving reads its whole window).
Summary TimeSocialEvents(int people, int runs);

}  // namespace pmf::bench
