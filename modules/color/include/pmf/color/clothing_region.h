// Where a person's shirt and trousers are in the image, from their keypoints
// (reference.md 3.5). Boxes are in image pixels, clipped to the image.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"

namespace pmf::color {

// [px] a region narrower or shorter than this after clipping is not
// returned: 4 x 4 = 16 pixels is about the fewest that k = 3 clusters can
// say anything about.
inline constexpr float kMinRegionSidePx = 4.0f;

// The torso patch. Needs the neck: keypoint kNeck or, when that is not
// visible, the mid-shoulder point (how the neck is defined, reference.md 3.1).
//  - Both hips (reference.md 3.5, the original's formula): width = |Lhip.x -
//    Rhip.x|, height = |neck.y - Rhip.y|, centre = (mean hip x, (2 neck.y +
//    Rhip.y + Lhip.y) / 4), box = centre +- (0.4 width, 0.35 height). A person
//    turned sideways has both hips on one spot; width is then at least
//    kMinHipSpanPerTorso * height so the box does not collapse.
//  - One hip: that hip stands in for both (height from it), the hip span is
//    0.737 shoulder spans (both shoulders seen) or 0.663 torso heights, and
//    the centre x is halfway between the neck and the hip.
//  - No hip, both shoulders (upper body only, a person close to the robot):
//    hips placed 1.112 shoulder spans below the neck, span 0.737 shoulder spans.
// These proportions are the Drillis-Contini segment lengths (Winter,
// "Biomechanics and Motor Control of Human Movement", fig. 4.1): shoulder
// width 0.259 H, hip width 0.191 H, shoulder height 0.818 H, hip height 0.530 H.
std::optional<core::Box> ShirtRegion(const core::Person& person, cv::Size image_size,
                                     float min_keypoint_score);

// A square patch at mid-thigh, of side kThighPatchPerLength * thigh length
// (so it scales with the person; the original used a fixed 8 x 8 px patch).
// Each leg with hip and knee visible gives one; with both legs the union
// when the two patches touch (legs together), else the leg whose hip and
// knee are seen more confidently; never the gap between the legs.
// No knee seen but hips: the knee is assumed straight below the hip at
// 0.851 torso heights (thigh 0.245 H / torso 0.288 H, Drillis-Contini), or
// 1.283 hip spans when the neck is not seen either: a patch just below the
// hips, right for a standing person.
std::optional<core::Box> TrouserRegion(const core::Person& person, cv::Size image_size,
                                       float min_keypoint_score);

// Mid-thigh width is about 0.4 thigh lengths (a ~50 cm girth is ~16 cm
// across; thigh 0.245 H ~ 43 cm at H = 175 cm). A square of side 0.25 L has
// a half-diagonal of 0.18 L < 0.2 L: it stays on the thigh at any leg angle,
// with a little slack for keypoint error.
inline constexpr float kThighPatchPerLength = 0.25f;
// Half the frontal hip span per torso height (0.191 / 0.288 / 2).
inline constexpr float kMinHipSpanPerTorso = 0.33f;

// The pixels `box` touches (rounded outward), clipped to the image; may be empty.
cv::Rect PixelRect(const core::Box& box, cv::Size image_size);

}  // namespace pmf::color
