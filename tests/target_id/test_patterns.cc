#include "test_patterns.h"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace pmf::target_id::synthetic {
namespace {

constexpr int kHeightAt1mPx = 150;
constexpr int kWidthAt1mPx = 106;

// One draw per statement: the order of draws inside one call's arguments is
// unspecified (clang and gcc differ, so the same seed drew other patterns in
// the clang sanitizer build). The statements keep gcc's order, last argument
// first, so the patterns the tests were written against stay the same.
cv::Scalar RandomColor(cv::RNG& rng) {
  const int third = rng.uniform(0, 256);
  const int second = rng.uniform(0, 256);
  const int first = rng.uniform(0, 256);
  return cv::Scalar(first, second, third);
}

void DrawShape(cv::Mat* image, cv::RNG& rng) {
  const int y = rng.uniform(0, image->rows);
  const int x = rng.uniform(0, image->cols);
  const cv::Point at(x, y);
  const int size = rng.uniform(6, std::max(8, image->cols / 6));
  switch (rng.uniform(0, 3)) {
    case 0:
      cv::circle(*image, at, size / 2, RandomColor(rng), cv::FILLED, cv::LINE_AA);
      break;
    case 1:
      cv::rectangle(*image, cv::Rect(at.x, at.y, size, size * 2 / 3), RandomColor(rng), cv::FILLED);
      break;
    default: {
      const std::string letter(1, static_cast<char>('A' + rng.uniform(0, 26)));
      cv::putText(*image, letter, at, cv::FONT_HERSHEY_SIMPLEX, size / 20.0, RandomColor(rng), 2,
                  cv::LINE_AA);
    }
  }
}

}  // namespace

cv::Mat TexturedPatch(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat image(size, CV_8UC3, RandomColor(rng));
  const int shapes = size.area() / 400;  // one per 20 x 20 px
  for (int i = 0; i < shapes; ++i) DrawShape(&image, rng);
  return image;
}

SceneConfig SmallScene() {
  SceneConfig scene;
  scene.canvas = {400, 300};
  scene.height_at_1m_px = kHeightAt1mPx;
  return scene;
}

Appearance PatternAppearance(std::uint64_t seed) {
  Appearance appearance;
  appearance.name = "pattern " + std::to_string(seed);
  appearance.description = "hand-made pattern, seed " + std::to_string(seed);
  appearance.front = TexturedPatch({kWidthAt1mPx, kHeightAt1mPx}, seed);
  return appearance;
}

const cv::Mat& PatternBackground() {
  static const cv::Mat wall = [] {
    cv::Mat patch = TexturedPatch(SmallScene().canvas, 1000);
    cv::GaussianBlur(patch, patch, {}, 1.5);
    return patch;
  }();
  return wall;
}

SyntheticFrame RenderPattern(std::uint64_t seed, const View& view) {
  return Render(PatternAppearance(seed), PatternBackground(), view, SmallScene());
}

std::vector<TurnFrame> PatternTurn(std::uint64_t seed, int frames) {
  return MakeTurn(PatternAppearance(seed), PatternBackground(), frames, /*seed=*/1, SmallScene());
}

std::vector<SyntheticFrame> PatternSequence(std::uint64_t seed, double distance_m, int frames,
                                            double first_deg, double noise_sigma,
                                            std::uint64_t noise_seed) {
  return MakeSequence(PatternAppearance(seed), PatternBackground(), distance_m, frames, first_deg,
                      noise_sigma, noise_seed, SmallScene());
}

AppearanceModelConfig SmallConfig() {
  AppearanceModelConfig config;
  config.model_images = 12;
  config.representatives = 4;
  config.threshold_distances_m = {1.0, 1.5, 2.0, 2.5, 3.0};
  return config;
}

std::shared_ptr<const AppearanceModel> SmallModel(std::uint64_t seed) {
  auto model = AppearanceModel::Build(PatternTurn(seed), SmallConfig());
  EXPECT_TRUE(model.ok()) << model.status();
  if (!model.ok()) return nullptr;
  return std::make_shared<const AppearanceModel>(*std::move(model));
}

}  // namespace pmf::target_id::synthetic
