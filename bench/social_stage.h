// What a stream adds per tracked person for the social cues: the zone with
// hysteresis, waving over the track's recent frames and the attention
// smoothed over the track (stream/social_events.h), on top of the per-frame
// height and attention that person_stages.h times.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "bench_stats.h"
#include "pmf/core/status.h"
#include "pmf/pose/movenet.h"

namespace pmf::bench {

// [ms] per person per frame of SocialEvents::Observe (default config) for
// `people` tracks at 10 Hz, after 3 s of frames so each track holds a full
// waving window (2 s) and attention window: projected average adults at 1-3 m,
// every other one with a hand held up (IsWaving reads its whole window).
Summary TimeSocialEvents(int people, int runs);

// Head orientation per face (social/head_orientation.h, default config):
// the people of `images` are found once by `detector`; each face the mesh
// takes (eyes >= 8 px apart) is timed `runs` times through the whole of it as
// configured (the crop and face mesh on XNNPACK, again on the landmarks' crop
// when it moves more than social.attention_mesh_recrop_min_move, the pose from the
// mesh), again with one mesh pass (social.attention_mesh_passes = 1), through
// again as a stream's continuing person (HeadOrientation::EstimateOnStream
// with the crop the face's own look left, the same frame standing in for the
// next), through the face mesh alone on XNNPACK and, the peer, the same
// network's ONNX file through OpenCV dnn on the same crop, and through the
// pose alone. Then the
// network alone (no crop) on the calling thread against a pool of the
// machine's threads, as many times.
struct HeadOrientationCosts {
  Summary per_face;        // [ms] as configured: 1-2 x (crop + mesh on XNNPACK) + pose
  Summary one_pass;        // [ms] crop + mesh + pose
  Summary on_stream;       // [ms] the previous frame's crop carried: mesh + pose
  Summary mesh_xnnpack;    // [ms] crop + mesh (XNNPACK) + mapping back
  Summary mesh_opencv;     // [ms] the same through OpenCV dnn
  Summary solve;           // [ms] the pose from the mesh's points and the angles alone
  Summary network_caller;  // [ms] the XNNPACK network alone, calling thread
  Summary network_pool;    // [ms] the same, pool or caller (XnnpackGraph::Invoke)
  int faces = 0;
  double mean_passes = 0.0;    // mesh runs per face as configured, over the faces
  double stream_passes = 0.0;  // the same on a stream (crop carried)
  // [ms] the mean of per_face's samples: what the faces cost together, the
  // second passes of the few included (the median is a one-pass face's).
  double per_face_mean_ms = 0.0;
};
core::StatusOr<HeadOrientationCosts> TimeHeadOrientation(pose::MoveNetDetector& detector,
                                                         const std::vector<cv::Mat>& images,
                                                         int runs);

}  // namespace pmf::bench
