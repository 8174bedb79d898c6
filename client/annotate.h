// Draws what pmf found on an image: a skeleton, a box, keypoint dots and a
// "#i Ada 0.87 sitting 2.4 m" label per person, arrows for pointing arms,
// marks for calling and crossed arms, the clothing regions with swatches of
// their colours, a track's trail, and a legend of the short tags used.
// Labels stay inside the image and clear of each other. Plain OpenCV on
// plain values; no gRPC here.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"

namespace pmf::client {

struct AnnotateOptions {
  // [0, 1] keypoints below this score are neither dotted nor joined. 0.3 is the
  // cut-off MoveNet's own demos use for "visible".
  float min_keypoint_score = 0.3f;
  // false: no clothing regions and swatches (they crowd a small image).
  bool draw_clothing = true;
};

using SkeletonEdge = std::pair<core::KeypointId, core::KeypointId>;

// The 16 COCO-17 limbs plus nose-neck, the one edge the derived neck adds.
std::span<const SkeletonEdge> SkeletonEdges();

// BGR colour of person `index`; neighbours in the list get distinct colours.
cv::Scalar PersonColor(int index);
// BGR colour of a track: the same id always gets the same colour.
cv::Scalar TrackColor(const std::string& track_id);

// A clothing region and its colours, dominant first.
struct ClothingOverlay {
  core::Box roi;                     // [px]
  std::vector<cv::Scalar> swatches;  // BGR
};

// What Analyze said about a person beyond the skeleton. Empty = not computed.
struct PersonFacts {
  std::string posture;               // "standing", "sitting", "lying", "undefined"
  std::optional<double> distance_m;  // [m]
  std::optional<double> height_m;    // [m] body height (social cues)
  bool attending = false;            // faces the camera (social cues): "@" on the tag
  bool waving = false;               // waving (social cues, a tracked person): "wave" on the tag
  int zone = 0;                      // engagement zone, 0 = unknown: "z1" on the tag
  // "pointing_left", "pointing_right", "call", "crossed", "none".
  std::string left_arm;
  std::string right_arm;
  std::optional<ClothingOverlay> shirt;
  std::optional<ClothingOverlay> trousers;
  // The stream tracker's id. When set, the person's colour and label follow
  // the track, so one person keeps one colour through a video.
  std::string track_id;
  // Who the face is: the gallery's name, else a short id ("?8d4b"); empty
  // when no face was recognised.
  std::string face;
  // [px] where the track's feet were in earlier frames, oldest first.
  std::vector<cv::Point> trail;
};

struct AnnotatedPerson {
  core::Person body;
  PersonFacts facts;
};

// Where the labels go: one tag per person, in the order of `people`, and
// the legend of the short tags when any is used. Every rect lies inside the
// image, and none overlaps another while the image has room for them.
struct LabelLayout {
  struct Tag {
    std::string text;  // "3f2b Ada 0.87 sitting 2.4 m h1.72 z2 @"
    cv::Rect rect;     // [px] the filled tag
    double font_scale = 0.0;
  };
  std::vector<Tag> tags;
  std::vector<std::string> legend;  // "z1-3 zone, 1 = nearest", "@ looks at the camera"
  cv::Rect legend_rect;             // empty when `legend` is
  double legend_font_scale = 0.0;
};
LabelLayout LayOutLabels(const cv::Size& image_size, const std::vector<AnnotatedPerson>& people);

// Returns a copy of `image` (8-bit, 1 or 3 channels; a grey image is turned
// into BGR) with every person drawn on it. Coordinates are image pixels,
// origin top-left. Line widths and text grow with the image size.
cv::Mat Annotate(const cv::Mat& image, const std::vector<AnnotatedPerson>& people,
                 const AnnotateOptions& options = {});
// Skeletons and boxes only.
cv::Mat Annotate(const cv::Mat& image, const std::vector<core::Person>& people,
                 const AnnotateOptions& options = {});

}  // namespace pmf::client
