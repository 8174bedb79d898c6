// Real photos beyond the synthetic turns: the Hawaiian-shirt model (from
// opencv basketball1.png) finds the same man in basketball2.png, a real
// later frame in which he has moved; and a model saved and loaded
// identifies a real-clothing sequence exactly as the one built.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "photo_fixtures.h"
#include "pmf/core/paths.h"
#include "pmf/target_id/identifier.h"
#include "same_result.h"

namespace pmf::target_id {
namespace {

// The Hawaiian crop is 340 px tall in the photos and 240 px (the synthetic
// camera's 1 m) in its model, so basketball2 is shrunk alike: he is at 1 m.
constexpr double kPhotoScale = 240.0 / 340.0;

core::Box Scaled(float x, float y, float w, float h) {
  const auto s = static_cast<float>(kPhotoScale);
  return {x * s, y * s, w * s, h * s};
}

const synthetic::Appearance* Find(const std::string& name) {
  for (const auto& a : synthetic::Appearances()) {
    if (a.name == name) return &a;
  }
  ADD_FAILURE() << "no appearance " << name << " in the labels";
  return nullptr;
}

TEST(PhotoTest, HawaiianShirtFoundInTheNextRealFrame) {
  const std::string file = (core::DataDir() / "opencv/basketball2.png").string();
  const cv::Mat photo = cv::imread(file, cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty()) << "missing test photo " << file << "; run scripts/setup";
  cv::Mat frame;
  cv::resize(photo, frame, {}, kPhotoScale, kPhotoScale, cv::INTER_AREA);
  // basketball2: the man in the printed shirt at the right edge (shirt
  // x 460-640, y 140-480 of the file) and the man in a plain dark T-shirt
  // on the left holding the ball (torso x 40-160, y 130-300). No depth.
  const std::vector<Candidate> candidates = {{Scaled(40, 130, 120, 170), 1.0},
                                             {Scaled(460, 140, 180, 340), 1.0}};
  for (const auto& appearance : synthetic::Appearances()) {
    const auto model = synthetic::BuildModel(appearance);
    ASSERT_NE(model, nullptr);
    Identifier identifier(model);
    auto result = identifier.Identify(frame, cv::Mat(), candidates);
    ASSERT_TRUE(result.ok()) << result.status();
    std::printf("basketball2 vs %-9s model: left %.2f (%d inliers), right %.2f (%d inliers)\n",
                appearance.name.c_str(), result->scores[0].score, result->scores[0].inliers,
                result->scores[1].score, result->scores[1].inliers);
    if (appearance.name == "hawaiian") {
      EXPECT_EQ(result->target, 1);
      EXPECT_GE(result->scores[1].score, 1.0);
    } else {
      EXPECT_EQ(result->target, -1) << appearance.name;
    }
    EXPECT_LT(result->scores[0].score, 1.0) << appearance.name << " claims the plain T-shirt";
  }
}

TEST(PhotoTest, SavedAndLoadedModelIdentifiesAlike) {
  const synthetic::Appearance* stripes = Find("stripes");
  ASSERT_NE(stripes, nullptr);
  const auto built = synthetic::BuildModel(*stripes);
  ASSERT_NE(built, nullptr);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "pmf_identify_photo_test.pmfmodel";
  ASSERT_TRUE(built->Save(file).ok());
  auto loaded = AppearanceModel::Load(file);
  std::filesystem::remove(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->name(), "stripes");
  Identifier a(built), b(std::make_shared<const AppearanceModel>(*std::move(loaded)));
  int accepted = 0;
  for (const auto& f : synthetic::MakeSequence(*stripes, synthetic::TestWall(), 1.5, 36, 2.5,
                                               /*noise_sigma=*/4.0, /*seed=*/5)) {
    const std::vector<Candidate> one = {{f.box, 1.5}};
    auto ra = a.Identify(f.bgr, f.depth_m, one);
    auto rb = b.Identify(f.bgr, f.depth_m, one);
    ASSERT_TRUE(ra.ok() && rb.ok());
    testing::ExpectSameResult(*ra, *rb);
    accepted += ra->target == 0;
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace pmf::target_id
