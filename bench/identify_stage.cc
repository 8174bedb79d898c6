#include "identify_stage.h"

#include <memory>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "pmf/target_id/identifier.h"
#include "synthetic_turn.h"

namespace pmf::bench {
namespace {

using target_id::synthetic::Appearance;
using target_id::synthetic::SyntheticFrame;

constexpr int kTurnFrames = 72;  // a turn filmed every 5 degrees (as tests/target_id)
constexpr int kTestFrames = 36;  // test turns every 10 degrees
constexpr double kDistancesM[] = {1.0, 1.5, 2.0, 2.5};
const cv::Size kCanvas(640, 480);

struct Samples {
  std::vector<double> target, stranger, extract, match, build;
};

core::StatusOr<std::shared_ptr<const target_id::AppearanceModel>> Build(
    const Appearance& appearance, const cv::Mat& wall, Samples* samples) {
  const std::vector<target_id::TurnFrame> turn =
      target_id::synthetic::MakeTurn(appearance, wall, kTurnFrames, /*seed=*/1);
  core::StatusOr<target_id::AppearanceModel> model = absl::UnknownError("not built");
  samples->build.push_back(Time([&] {
    model = target_id::AppearanceModel::Build(turn, target_id::AppearanceModelConfig{});
  }));
  PMF_RETURN_IF_ERROR(model.status());
  return std::make_shared<const target_id::AppearanceModel>(*std::move(model));
}

// Times Identify on every frame of `sequence` (one candidate per frame).
core::Status TimeSequence(const std::shared_ptr<const target_id::AppearanceModel>& model,
                          const std::vector<SyntheticFrame>& sequence,
                          std::vector<double>* samples) {
  target_id::Identifier identifier(model);
  for (const SyntheticFrame& f : sequence) {
    const std::vector<target_id::Candidate> one = {{f.box, f.view.distance_m}};
    core::Status status;
    samples->push_back(Time([&] { status = identifier.Identify(f.bgr, f.depth_m, one).status(); }));
    PMF_RETURN_IF_ERROR(status);
  }
  return absl::OkStatus();
}

// The two steps of one candidate on its own: SIFT on the box, then the
// matching against one model image.
core::Status TimeSteps(const target_id::AppearanceModel& model, const SyntheticFrame& f,
                       Samples* samples) {
  const cv::Rect box(static_cast<int>(f.box.x), static_cast<int>(f.box.y),
                     static_cast<int>(f.box.width), static_cast<int>(f.box.height));
  cv::Mat gray, mask;
  cv::cvtColor(f.bgr(box), gray, cv::COLOR_BGR2GRAY);
  const double tolerance_m = model.config().foreground_tolerance_m;
  cv::inRange(f.depth_m(box), f.view.distance_m - tolerance_m, f.view.distance_m + tolerance_m,
              mask);
  core::StatusOr<target_id::Features> features = absl::UnknownError("not run");
  samples->extract.push_back(
      Time([&] { features = target_id::ExtractFeatures(gray, mask, model.config().match); }));
  PMF_RETURN_IF_ERROR(features.status());
  core::Status status;
  samples->match.push_back(Time([&] {
    status =
        target_id::CountMatches(model.image(0).features, *features, model.config().match).status();
  }));
  return status;
}

}  // namespace

core::StatusOr<IdentifyStageCosts> TimeIdentifyStage(const std::filesystem::path& labels,
                                                     const std::filesystem::path& data_dir,
                                                     int runs) {
  PMF_ASSIGN_OR_RETURN(const std::vector<Appearance> appearances,
                       target_id::synthetic::LoadAppearances(labels, data_dir));
  if (appearances.size() < 2) return absl::FailedPreconditionError("need 2 appearances");
  PMF_ASSIGN_OR_RETURN(const cv::Mat turn_wall, target_id::synthetic::LoadBackground(
                                                    data_dir / "opencv/aloeL.jpg", kCanvas));
  PMF_ASSIGN_OR_RETURN(const cv::Mat test_wall, target_id::synthetic::LoadBackground(
                                                    data_dir / "face-api/sample3.jpg", kCanvas));
  Samples samples;
  std::vector<std::shared_ptr<const target_id::AppearanceModel>> models;
  for (const Appearance& a : appearances) {
    PMF_ASSIGN_OR_RETURN(auto model, Build(a, turn_wall, &samples));
    models.push_back(std::move(model));
  }
  for (std::size_t i = 0; i < appearances.size(); ++i) {
    const std::size_t stranger = (i + 1) % appearances.size();
    for (double d : kDistancesM) {
      const auto own = target_id::synthetic::MakeSequence(appearances[i], test_wall, d, kTestFrames,
                                                          2.5, /*noise_sigma=*/4.0, 100 * i + 1);
      const auto other = target_id::synthetic::MakeSequence(
          appearances[stranger], test_wall, d, kTestFrames, 2.5, /*noise_sigma=*/4.0, 100 * i + 2);
      for (int run = 0; run < runs; ++run) {
        PMF_RETURN_IF_ERROR(TimeSequence(models[i], own, &samples.target));
        PMF_RETURN_IF_ERROR(TimeSequence(models[i], other, &samples.stranger));
        for (const SyntheticFrame& f : own) PMF_RETURN_IF_ERROR(TimeSteps(*models[i], f, &samples));
      }
    }
  }
  IdentifyStageCosts costs;
  costs.appearances = static_cast<int>(appearances.size());
  costs.target = Summarise(samples.target);
  costs.stranger = Summarise(samples.stranger);
  costs.extract = Summarise(samples.extract);
  costs.match = Summarise(samples.match);
  costs.build = Summarise(samples.build);
  return costs;
}

}  // namespace pmf::bench
