#include "photo_fixtures.h"

#include <gtest/gtest.h>

#include "pmf/core/paths.h"

namespace pmf::target_id::synthetic {
namespace {

constexpr int kTurnFrames = 72;  // a turn filmed every 5 degrees
const cv::Size kCanvas(640, 480);

cv::Mat Wall(const char* file) {
  auto wall = LoadBackground(core::DataDir() / file, kCanvas);
  EXPECT_TRUE(wall.ok()) << wall.status();
  return wall.ok() ? *wall : cv::Mat(kCanvas, CV_8UC3, cv::Scalar(128, 128, 128));
}

}  // namespace

const std::vector<Appearance>& Appearances() {
  static const std::vector<Appearance> appearances = [] {
    auto loaded = LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir());
    EXPECT_TRUE(loaded.ok()) << loaded.status();
    return loaded.ok() ? *loaded : std::vector<Appearance>{};
  }();
  return appearances;
}

const cv::Mat& TurnWall() {
  static const cv::Mat wall = Wall("opencv/aloeL.jpg");
  return wall;
}

const cv::Mat& TestWall() {
  static const cv::Mat wall = Wall("face-api/sample3.jpg");
  return wall;
}

std::shared_ptr<const AppearanceModel> BuildModel(const Appearance& appearance) {
  auto model = AppearanceModel::Build(MakeTurn(appearance, TurnWall(), kTurnFrames, /*seed=*/1),
                                      AppearanceModelConfig{});
  EXPECT_TRUE(model.ok()) << appearance.name << ": " << model.status();
  if (!model.ok()) return nullptr;
  model->set_name(appearance.name);
  return std::make_shared<const AppearanceModel>(*std::move(model));
}

double Fraction(int part, int whole) { return whole > 0 ? static_cast<double>(part) / whole : 0.0; }

}  // namespace pmf::target_id::synthetic
