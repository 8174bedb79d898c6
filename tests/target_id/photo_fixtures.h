// Shared by the real-photo identification tests: the labelled clothing
// (labels/appearances.txt), the walls behind, and models of their turns
// built with the paper's configuration.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/target_id/appearance_model.h"
#include "synthetic_turn.h"

namespace pmf::target_id::synthetic {

// The labelled appearances; an empty list (and a test failure naming
// scripts/setup) when the photos are missing.
const std::vector<Appearance>& Appearances();

// Behind the model turns: opencv aloeL.jpg (a potted aloe on a patterned
// cloth). Behind the test sequences: face-api sample3.jpg (a bar), so no
// test sees the model's background.
const cv::Mat& TurnWall();
const cv::Mat& TestWall();

// The model of `appearance`'s 72-frame turn (every 5 degrees) at 1 m with
// the default config (paper 000 constants); nullptr and a failure if not.
std::shared_ptr<const AppearanceModel> BuildModel(const Appearance& appearance);

// Fraction [0, 1] of `part` in `whole`; 0 for an empty whole.
double Fraction(int part, int whole);

}  // namespace pmf::target_id::synthetic
