#include "pmf/following/clothing.h"

#include "pmf/color/color_space.h"

namespace pmf::following {
namespace {

std::vector<target_id::ColourCluster> Clusters(const std::optional<color::ClothingColors>& region) {
  std::vector<target_id::ColourCluster> clusters;
  if (!region) return clusters;
  for (const color::NamedColor& colour : region->colors) {
    if (colour.fraction <= 0.0f) continue;
    const color::Lab lab = color::RgbToLab(colour.rgb);
    clusters.push_back({cv::Vec3f(lab.l, lab.a, lab.b), colour.fraction});
  }
  return clusters;
}

}  // namespace

pipeline::Features FollowingFeatures() {
  pipeline::Features features = pipeline::Features::PoseOnly();
  features.clothing = true;
  return features;
}

target_id::ClothingSignature SignatureOf(const pipeline::PersonAnalysis& person) {
  return {Clusters(person.shirt), Clusters(person.trousers)};
}

core::StatusOr<std::vector<SeenPerson>> FindPeople(
    pipeline::Pipeline& pipeline, const cv::Mat& bgr,
    std::optional<std::chrono::steady_clock::time_point> deadline) {
  pipeline::AnalyzeOptions options;
  options.features = FollowingFeatures();
  options.deadline = deadline;
  PMF_ASSIGN_OR_RETURN(const pipeline::FrameAnalysis analysis, pipeline.Analyze(bgr, options));
  std::vector<SeenPerson> people;
  for (const pipeline::PersonAnalysis& person : analysis.people) {
    people.push_back({person.body.bbox, SignatureOf(person)});
  }
  return people;
}

target_id::ClothingSignature ClothingInBox(std::span<const SeenPerson> people,
                                           const core::Box& box) {
  const SeenPerson* best = nullptr;
  double best_iou = kSamePersonIou;
  for (const SeenPerson& person : people) {
    const double iou = core::IntersectionOverUnion(person.box, box);
    if (iou >= best_iou) {
      best_iou = iou;
      best = &person;
    }
  }
  return best != nullptr ? best->clothing : target_id::ClothingSignature{};
}

}  // namespace pmf::following
