// How the scene is lit, estimated from the whole frame, so that a garment is
// named by the colour it has and not by the light it is seen in: a white shirt
// in a dim room reaches the camera as gray, dark green or burgundy as near
// black, and a warm lamp turns white to beige. The colour stage multiplies
// each pixel's linear RGB by the scene's gains before it clusters and names.
//
// Two estimates, both the textbook ones (docs/clothing.md):
//  - Exposure: the frame's key, the log-average luminance exp(mean ln(Y))
//    (Reinhard et al., "Photographic tone reproduction for digital images",
//    SIGGRAPH 2002, eq. 1), is brought up to a normal key. Only brightened,
//    never darkened: a bright frame's colours are already readable, and a
//    frame that is mostly sky would otherwise darken the people in it.
//    Past max_exposure_gain only while the frame's white point (its brightest
//    1 %) stays below clipping: the white-patch assumption (Land's retinex,
//    "max-RGB") that the brightest part of a scene is white.
//  - White balance: the illuminant as the Minkowski p-norm of each linear
//    channel ("shades of gray", Finlayson and Trezzi, CIC 2004; p = 6 is their
//    best on real photos), each channel scaled to the three's mean, the gains
//    kept within a band so a frame full of one colour (a lawn, a red wall)
//    cannot paint everything its opposite.
#pragma once

#include <array>

#include <opencv2/core.hpp>

#include "pmf/core/status.h"

namespace pmf::color {

struct SceneLightConfig {
  // false: no correction (gains 1), the colour stage as before this estimate.
  bool correct = true;
  // The key a normally exposed frame has: 0.18, "middle gray" (Reinhard's
  // a = 0.18, an 18 % reflectance gray card).
  float target_key = 0.18f;
  // [x] the largest exposure gain, 1.7 (three quarters of a stop). Fitted on
  // half A of tests/pipeline/labels/clothing_unseen.txt together with the
  // first tuning set, labels/people.txt, which must still pass: on half A
  // (garments right) 1: 75 %, 1.5: 78 %, 1.7: 79 %, 2: 82 %, 4: 66 %; on
  // people.txt's shirts 1.7 and below 19/21, 2: 17/21 (a bluish gray shirt
  // brightened into light blue). Past that a black jacket in a dim room is
  // lifted to dim gray and a pale pink to white.
  float max_exposure_gain = 1.7f;
  // [x] past max_exposure_gain, a frame whose key asks for more is brightened
  // further while its white point (the luminance of its brightest
  // white_point_share, clipped pixels included) stays below white_point_target:
  // a frame that is dark throughout, its brightest thing a white shirt in
  // shade, is underexposed, not dark. 1 = no such extension.
  float max_white_point_gain = 3.0f;
  // [0, 1] the share of the frame's pixels that make its white point: the
  // brightest 1 %, a white collar or a lamp, not a single specular glint.
  float white_point_share = 0.01f;
  // [linear luminance] where the white point may be brought to: just below
  // clipping (sRGB 250, scene_light.cc's kClipped), the white-patch
  // assumption (Land's retinex; "max-RGB") that the brightest part of a
  // frame is white.
  float white_point_target = 0.95f;
  // [x] a channel's white-balance gain stays within [1 / this, this]: 1.25
  // corrects a tungsten or shade cast by about a third of the way and leaves a
  // frame dominated by one colour largely alone (on half A: 1 = no balance,
  // 1.25 and 1.5 within one garment of each other).
  float max_white_balance_gain = 1.25f;

  template <class Fields>
  void VisitFields(Fields& f) {
    f("correct_light", correct);
    f("light_target_key", target_key);
    f("light_max_exposure_gain", max_exposure_gain);
    f("light_max_white_point_gain", max_white_point_gain);
    f("light_white_point_share", white_point_share);
    f("light_white_point_target", white_point_target);
    f("light_max_white_balance_gain", max_white_balance_gain);
  }
  core::Status Validate() const;
};

// Multipliers of linear (decoded sRGB) R, G and B; (1, 1, 1) leaves a colour
// as it is.
struct SceneLight {
  std::array<float, 3> gain{1.0f, 1.0f, 1.0f};
  float exposure_gain = 1.0f;  // the exposure part of `gain`, for logs and tests
  // `rgb` (R, G, B) as it would look under the normal light: linear RGB
  // times the gains, clipped to 1, encoded back to sRGB.
  cv::Vec3b Correct(cv::Vec3b rgb) const;
};

// The gains for the 8-bit BGR frame `bgr` (at most ~4096 pixels sampled on a
// grid: ~0.1 ms). Clipped pixels (a lamp, a window) are left out of the white
// balance, which they would pull to gray. Gains 1 for an empty image or when
// `config.correct` is false.
SceneLight EstimateSceneLight(const cv::Mat& bgr, const SceneLightConfig& config);

}  // namespace pmf::color
