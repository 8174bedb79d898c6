// One person of one frame as a stream reports it: what the pipeline found,
// plus what the stream's track adds (id, smoothed height, social cues over
// its recent frames). Also a stream's latest description of a track.
#pragma once

#include <optional>
#include <string>

#include "pmf/pipeline/pipeline.h"
#include "pmf/social/attention.h"

namespace pmf::stream {

struct TrackedPerson {
  pipeline::PersonAnalysis analysis;  // this frame's stages, as the pipeline returned them
  std::string track_id;               // empty: not tracked (a one-off image)
  double track_score = 0.0;           // [0, 1] general score of the association
  // [m] The track's median height when it has one, else this frame's; unset
  // when neither was measured.
  std::optional<double> height_m;
  // Engagement zone 1-3 (social cues asked): the track's, with hysteresis;
  // for a one-off image this frame's alone. 0 = no position, or not asked.
  int zone = 0;
  bool waving = false;  // over the track's recent frames (social cues asked)
  // Social cues asked on a track: smoothed over its recent frames; otherwise
  // this frame's own. Unset when this frame saw no head.
  std::optional<social::Attention> attention;
};

}  // namespace pmf::stream
