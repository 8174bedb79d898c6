#include "pmf/following/clothing.h"

#include <algorithm>

namespace pmf::following {
namespace {

std::vector<target_id::ColourCluster> Clusters(const std::optional<color::ClothingColors>& region) {
  std::vector<target_id::ColourCluster> clusters;
  if (!region) return clusters;
  for (const color::NamedColor& colour : region->colors) {
    if (colour.fraction <= 0.0f) continue;
    clusters.push_back({target_id::LabOf(colour.rgb), colour.fraction});
  }
  return clusters;
}

double Iou(const core::Box& a, const core::Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.x + a.width, b.x + b.width);
  const double y1 = std::min(a.y + a.height, b.y + b.height);
  const double overlap = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double both =
      static_cast<double>(a.width) * a.height + static_cast<double>(b.width) * b.height - overlap;
  return both > 0.0 ? overlap / both : 0.0;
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
    const double iou = Iou(person.box, box);
    if (iou >= best_iou) {
      best_iou = iou;
      best = &person;
    }
  }
  return best != nullptr ? best->clothing : target_id::ClothingSignature{};
}

}  // namespace pmf::following
