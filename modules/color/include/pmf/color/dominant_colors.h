// The colour stage's clustering: the dominant colours of one image region
// (reference.md 3.5), named and ordered by their share of the region.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pmf/color/color_names.h"
#include "pmf/color/scene_light.h"
#include "pmf/core/status.h"

namespace pmf::color {

struct ColorConfig {
  // k of the k-means; original k = 3 (reference.md 3.5): a garment's colour, a
  // second colour (print, stripes, shadow) and whatever leaks in at the edges.
  int clusters = 3;
  // [px] pixels of one region clustered at most; larger regions are sampled
  // on a regular grid. 1024 = a 32 x 32 grid: the fraction of a colour is
  // then known to about 1.5 % (binomial standard error at 50 %), and one
  // region costs about 0.25 ms (timing printed by dominant_colors_test).
  int max_samples = 1024;
  // Lloyd iterations per k-means attempt; 3 well-seeded clusters converge in
  // under 10 on clothing, 20 is a cap for pathological regions.
  int max_iterations = 20;
  // k-means++ seedings per region, the one with the lowest sum of squares kept.
  int attempts = 3;
  // [CIEDE2000] clusters whose mean colours are closer than this (or that get
  // the same name) are merged into one colour: k = 3 on a plain garment
  // otherwise splits its pixel noise into three near-identical colours. 5 is
  // the median distance between a CSS colour and its nearest CSS neighbour,
  // i.e. closer than two colours the name table tells apart.
  float merge_delta_e = 5.0f;
  // [0, 1] a keypoint counts when its score is above this; original: > 0.1
  // (reference.md 3.1). Used by the region functions of clothing.h.
  float min_keypoint_score = 0.1f;
  // Leave skin-coloured pixels (skin.h) out of the clustering when at least
  // `min_garment_share` of the region is something else; fractions are then
  // shares of the remaining pixels. A quarter: a low-cut top or a short
  // sleeve bares at most about half the shirt region on the labelled photos,
  // and below a quarter the "rest" is mostly edges and shadow.
  bool exclude_skin = true;
  float min_garment_share = 0.25f;
  // [0, 1] the colour with the most pixels at the region's edges is reported
  // first (the fabric, not the print in its middle) when it covers at least
  // this share of the region. A quarter: the same floor as min_garment_share;
  // on half A of the unseen colour set 0.15-0.35 gave the same answers.
  float min_fabric_share = 0.25f;
  // A region whose first colour is black but which also holds a dark hue
  // (chromatic family, CIELAB L* at most shadowed_hue_max_lightness) on at
  // least min_shadowed_hue_share of its pixels reports the hue first: navy,
  // dark green or burgundy cloth in poor light is near black in its folds
  // and keeps its hue where the light falls, while black cloth's lit parts
  // are gray, not coloured. 0 = off. Fitted on half A of
  // tests/pipeline/labels/clothing_unseen.txt with labels/people.txt, which
  // must still pass: share 0.15 named a black shirt of people.txt "dark slate
  // blue" (18/21), 0.2 and 0.25 keep it black (19/21) with the same 60/76 on
  // half A; L* 30 rather than 25 adds one of half A's navy trousers (a lit
  // hue is rarely darker than that), 35 gives the same.
  float min_shadowed_hue_share = 0.2f;
  float shadowed_hue_max_lightness = 30.0f;
  // How the frame's light is corrected before clustering (scene_light.h).
  SceneLightConfig light;

  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("clusters", clusters);
    f("max_samples", max_samples);
    f("max_iterations", max_iterations);
    f("attempts", attempts);
    f("merge_delta_e", merge_delta_e);
    f("min_keypoint_score", min_keypoint_score);
    f("exclude_skin", exclude_skin);
    f("min_garment_share", min_garment_share);
    f("min_fabric_share", min_fabric_share);
    f("min_shadowed_hue_share", min_shadowed_hue_share);
    f("shadowed_hue_max_lightness", shadowed_hue_max_lightness);
    light.VisitFields(f);
  }
  core::Status Validate() const;
};

// The k-means colours of the pixels of `roi` in the 8-bit BGR image `bgr`,
// each pixel first corrected by `light` (the frame's, EstimateSceneLight),
// dominant (largest fraction) first; fractions sum to 1. Skin is left out
// (ColorConfig::exclude_skin). Deterministic.
// InvalidArgument for an empty or non-CV_8UC3 image, an empty roi, a roi not
// inside the image, or an invalid config; never throws.
core::StatusOr<std::vector<NamedColor>> DominantColors(const cv::Mat& bgr, const cv::Rect& roi,
                                                       const ColorConfig& config,
                                                       const SceneLight& light = {});

}  // namespace pmf::color
