#include "person_stages.h"

#include <chrono>
#include <optional>

#include "pmf/color/clothing.h"
#include "pmf/geometry/default_profile.h"
#include "pmf/geometry/gesture.h"
#include "pmf/geometry/position.h"
#include "pmf/geometry/posture.h"
#include "pmf/geometry/stature.h"
#include "pmf/pose/small_people.h"
#include "pmf/social/attention.h"

namespace pmf::bench {
namespace {}  // namespace

PersonStageCosts TimePersonStages(pose::MoveNetDetector& detector,
                                  const std::vector<cv::Mat>& images, int runs) {
  struct Seen {
    const cv::Mat* image;
    core::Person person;
  };
  std::vector<Seen> seen;
  for (const cv::Mat& image : images) {
    const auto people = detector.Detect(image);
    if (!people.ok()) continue;
    for (const core::Person& person : *people) seen.push_back({&image, person});
  }
  std::vector<double> position, posture, gestures, clothing, social, all;
  const geometry::PostureConfig posture_config;
  const geometry::GestureConfig gesture_config;
  const geometry::PositionConfig position_config;
  const color::ColorConfig color_config;
  const geometry::StatureConfig stature_config;
  const social::AttentionConfig attention_config;
  for (int run = 0; run < runs; ++run) {
    for (const Seen& s : seen) {
      geometry::CameraModel camera;
      camera.image_width = s.image->cols;
      camera.image_height = s.image->rows;
      std::optional<geometry::Position> where;
      const double p = Time([&] {
        const auto profile = geometry::DefaultProfile(camera);
        where = geometry::EstimatePosition(s.person, profile, camera, position_config);
      });
      geometry::Posture how = geometry::Posture::kUndefined;
      const double q = Time([&] {
        how = geometry::ClassifyPosture(s.person, s.image->rows, posture_config).posture;
      });
      const double g = Time([&] { (void)geometry::ClassifyGestures(s.person, gesture_config); });
      // The scene's light is estimated once per frame in the pipeline; timed
      // here with every person, so this is an upper bound of the stage.
      const double c = Time([&] {
        const color::SceneLight light = color::EstimateSceneLight(*s.image, color_config.light);
        (void)color::AnalyzeShirt(*s.image, s.person, color_config, light);
        (void)color::AnalyzeTrousers(*s.image, s.person, color_config, light);
      });
      const double h = Time([&] {
        (void)geometry::EstimateStature(s.person, camera, how, where, stature_config);
        (void)social::EstimateAttention(s.person, attention_config);
      });
      position.push_back(p);
      posture.push_back(q);
      gestures.push_back(g);
      clothing.push_back(c);
      social.push_back(h);
      all.push_back(p + q + g + c + h);
    }
  }
  return {
      static_cast<int>(seen.size()), Summarise(position), Summarise(posture), Summarise(gestures),
      Summarise(clothing),           Summarise(social),   Summarise(all)};
}

Summary TimeSmallPeopleLook(pose::MoveNetDetector& detector, const std::vector<cv::Mat>& frames,
                            int runs, int* frames_with_small_people) {
  const pose::SmallPeopleConfig config;
  const double scale_limit = config.max_input_height_px;
  std::vector<std::pair<const cv::Mat*, std::vector<core::Person>>> work;
  for (const cv::Mat& frame : frames) {
    auto people = detector.Detect(frame);
    if (!people.ok()) continue;
    const double scale = std::min(static_cast<double>(detector.config().input_width) / frame.cols,
                                  static_cast<double>(detector.config().input_height) / frame.rows);
    bool has_small = false;
    for (const core::Person& p : *people) has_small |= p.bbox.height * scale < scale_limit;
    if (has_small) work.emplace_back(&frame, *std::move(people));
  }
  *frames_with_small_people = static_cast<int>(work.size());
  std::vector<double> samples;
  for (int run = 0; run < runs; ++run) {
    for (const auto& item : work) {
      const cv::Mat& frame = *item.first;  // not a binding: clang 14 cannot capture one
      std::vector<core::Person> copy = item.second;
      samples.push_back(
          Time([&] { (void)pose::LookAgainAtSmallPeople(detector, frame, config, copy); }));
    }
  }
  return Summarise(samples);
}

}  // namespace pmf::bench
