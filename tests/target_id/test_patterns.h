// Hand-made clothing for the fast identification tests: a coloured ground
// with random filled circles, boxes and letters (fixed seeds), textured
// enough for SIFT and different for every seed. No photos needed; a smaller
// camera than the photo tests' (400x300, a person 150 px tall at 1 m) keeps
// every model build well under a second.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pmf/target_id/appearance_model.h"
#include "synthetic_turn.h"

namespace pmf::target_id::synthetic {

inline constexpr int kPatternTurnFrames = 24;  // every 15 degrees

// BGR image of `size` with the pattern of `seed`.
cv::Mat TexturedPatch(cv::Size size, std::uint64_t seed);

// The unit tests' camera: canvas 400x300, 150 px at 1 m.
SceneConfig SmallScene();

// A person wearing pattern `seed` on the front, at SmallScene's 1-m size.
Appearance PatternAppearance(std::uint64_t seed);

// The wall behind the people: the pattern of seed 1000, blurred.
const cv::Mat& PatternBackground();

// A person in pattern `seed` seen as `view` by the SmallScene camera.
SyntheticFrame RenderPattern(std::uint64_t seed, const View& view);
// The turn of pattern `seed` at 1 m: `frames` frames, mild noise.
std::vector<TurnFrame> PatternTurn(std::uint64_t seed, int frames = kPatternTurnFrames);
// A test turn of pattern `seed` (see MakeSequence).
std::vector<SyntheticFrame> PatternSequence(std::uint64_t seed, double distance_m, int frames,
                                            double first_deg, double noise_sigma,
                                            std::uint64_t noise_seed);

// A small, quickly built config: 12 model images, 4 representatives, five
// threshold distances (the algorithm is the paper's; only the sizes shrink).
AppearanceModelConfig SmallConfig();

// The model of PatternTurn(seed) with SmallConfig(); nullptr (and a test
// failure) if building fails.
std::shared_ptr<const AppearanceModel> SmallModel(std::uint64_t seed);

}  // namespace pmf::target_id::synthetic
