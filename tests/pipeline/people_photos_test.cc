// Posture and shirt colour of the people in real photos, through the whole
// pipeline with the real pose model, against labels/people.txt. Prints the
// confusion tables (pmf's posture rules next to the original rules on the same
// keypoints) and asserts the bars: posture >= 90 % right, shirt colour
// family >= 85 % right.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "confusion.h"
#include "people_labels.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

using testing::Confusion;
using testing::ImageLabel;
using testing::PersonLabel;

// A labelled nose further than this share of the image's longer side from
// every detected nose counts as a person not found (a miss, scored wrong).
constexpr double kMatchTolerance = 0.1;

const std::vector<std::string> kPostureColumns = {"standing", "sitting", "lying", "undefined",
                                                  "missed"};

struct Results {
  Confusion posture;           // pmf's rules
  Confusion original_posture;  // the original rules on the same keypoints
  Confusion shirt;
  // The original naming (reference.md 3.5: HSV thresholds) of the same dominant cluster.
  Confusion original_shirt;
  std::vector<std::string> errors;  // set-up failures
};

// With the legs out of view the skeleton cannot tell: "undefined" is right too.
bool PostureRight(geometry::Posture truth, bool legs_visible, geometry::Posture said) {
  return said == truth || (!legs_visible && said == geometry::Posture::kUndefined);
}

std::string TruthRow(geometry::Posture truth, bool legs_visible) {
  return std::string(geometry::PostureName(truth)) +
         (legs_visible ? " (legs seen)" : " (legs hidden)");
}

// Index of the detected person whose nose is nearest `nose`, within tolerance; -1 if none.
int NearestByNose(const FrameAnalysis& analysis, cv::Point2f nose, std::vector<bool>& used) {
  const double tolerance = kMatchTolerance * std::max(analysis.image_width, analysis.image_height);
  int best = -1;
  double best_distance = tolerance;
  for (std::size_t i = 0; i < analysis.people.size(); ++i) {
    if (used[i]) continue;
    const core::Keypoint& found = analysis.people[i].body.at(core::KeypointId::kNose);
    const double d = std::hypot(found.x - nose.x, found.y - nose.y);
    if (d <= best_distance) {
      best = static_cast<int>(i);
      best_distance = d;
    }
  }
  if (best >= 0) used[static_cast<std::size_t>(best)] = true;
  return best;
}

void ScorePosture(Results& results, geometry::Posture truth, bool legs_visible,
                  const PersonAnalysis* found, int image_height) {
  const std::string row = TruthRow(truth, legs_visible);
  if (found == nullptr || !found->posture) {
    results.posture.Add(row, "missed", false);
    results.original_posture.Add(row, "missed", false);
    return;
  }
  const geometry::Posture said = found->posture->posture;
  const bool right = PostureRight(truth, legs_visible, said);
  results.posture.Add(row, std::string(geometry::PostureName(said)), right);
  const core::Keypoint& nose = found->body.at(core::KeypointId::kNose);
  const geometry::PostureScores& s = found->posture->scores;
  std::printf(
      "  posture at (%4.0f, %4.0f) %-22s said %-9s (standing %.2f, sitting %.2f, lying %.2f)%s\n",
      nose.x, nose.y, row.c_str(), std::string(geometry::PostureName(said)).c_str(), s.standing,
      s.sitting, s.lying, right ? "" : "  <- wrong");
  const geometry::Posture original =
      geometry::OriginalPosture(found->body, image_height, geometry::kDefaultMinKeypointScore)
          .posture;
  results.original_posture.Add(row, std::string(geometry::PostureName(original)),
                               PostureRight(truth, legs_visible, original));
}

void ScoreShirt(Results& results, const PersonLabel& label, const PersonAnalysis* found) {
  if (label.shirt.empty()) return;
  std::string truth;
  for (color::ColorFamily f : label.shirt) {
    if (!truth.empty()) truth += '/';
    truth += color::FamilyName(f);
  }
  if (found == nullptr || !found->shirt || found->shirt->colors.empty()) {
    results.shirt.Add(truth, "missed", false);
    results.original_shirt.Add(truth, "missed", false);
    return;
  }
  const color::NamedColor& dominant = found->shirt->colors.front();
  const color::ColorFamily said = dominant.family;
  auto acceptable = [&](color::ColorFamily family) {
    return std::find(label.shirt.begin(), label.shirt.end(), family) != label.shirt.end();
  };
  const bool right = acceptable(said);
  results.shirt.Add(truth, std::string(color::FamilyName(said)), right);
  const color::ColorFamily original =
      color::OriginalFamily(dominant.hue_deg, dominant.saturation, dominant.value);
  results.original_shirt.Add(truth, std::string(color::FamilyName(original)), acceptable(original));
  std::printf("  shirt %-28s %-14s said %-22s (%s)%s\n", label.where.c_str(), truth.c_str(),
              found->shirt->colors.front().name.c_str(),
              std::string(color::FamilyName(said)).c_str(), right ? "" : "  <- wrong");
}

void ScoreImage(Pipeline& pipeline, const ImageLabel& label, Results& results) {
  auto image = testing::LoadLabelledImage(label);
  if (!image.ok()) {
    results.errors.push_back(image.status().ToString());
    return;
  }
  auto analysis = pipeline.Analyze(*image);
  if (!analysis.ok()) {
    results.errors.push_back(label.file + ": " + analysis.status().ToString());
    return;
  }
  std::printf(
      "%s%s%s: %zu people\n", label.file.c_str(),
      label.frame >= 0 ? (" frame " + std::to_string(label.frame)).c_str() : "",
      label.rotate_degrees ? (" turned " + std::to_string(label.rotate_degrees)).c_str() : "",
      analysis->people.size());
  if (label.everyone_posture) {
    for (const PersonAnalysis& person : analysis->people) {
      ScorePosture(results, *label.everyone_posture, label.everyone_legs_visible, &person,
                   image->rows);
    }
  }
  const cv::Size unrotated =
      label.rotate_degrees ? cv::Size(image->rows, image->cols) : image->size();
  std::vector<bool> used(analysis->people.size(), false);
  for (const PersonLabel& person : label.people) {
    const int index =
        NearestByNose(*analysis, testing::RotatePoint(label, person.nose, unrotated), used);
    const PersonAnalysis* found =
        index < 0 ? nullptr : &analysis->people[static_cast<std::size_t>(index)];
    if (person.posture)
      ScorePosture(results, *person.posture, person.legs_visible, found, image->rows);
    ScoreShirt(results, person, found);
  }
}

const Results& AllResults() {
  static const Results* results = [] {
    auto* r = new Results;
    auto labels = testing::LoadPeopleLabels(PMF_PEOPLE_LABELS);
    if (!labels.ok()) {
      r->errors.push_back(labels.status().ToString());
      return r;
    }
    auto pipeline = Pipeline::Create(PipelineConfig{});
    if (!pipeline.ok()) {
      r->errors.push_back(pipeline.status().ToString() + " (run scripts/setup)");
      return r;
    }
    for (const ImageLabel& label : *labels) ScoreImage(**pipeline, label, *r);
    r->posture.Print("posture, pmf rules", kPostureColumns);
    r->original_posture.Print("posture, original rules", kPostureColumns);
    std::vector<std::string> families;
    for (std::size_t i = 0; i < color::kNumColorFamilies; ++i) {
      families.emplace_back(color::FamilyName(static_cast<color::ColorFamily>(i)));
    }
    families.push_back("missed");
    r->shirt.Print("shirt colour family", families);
    r->original_shirt.Print("shirt colour family, original HSV rule on the same clusters",
                            families);
    return r;
  }();
  return *results;
}

TEST(PeoplePhotosTest, EveryLabelledImageLoadsAndRuns) {
  for (const std::string& error : AllResults().errors) ADD_FAILURE() << error;
}

TEST(PeoplePhotosTest, PostureIsRightForAtLeast90PercentOfPeople) {
  const Results& r = AllResults();
  ASSERT_GE(r.posture.scored(), 40) << "labels/people.txt lost people";
  EXPECT_GE(r.posture.Accuracy(), 0.90) << r.posture.right() << "/" << r.posture.scored();
}

TEST(PeoplePhotosTest, PmfPostureRulesBeatTheOriginalRules) {
  const Results& r = AllResults();
  EXPECT_GT(r.posture.Accuracy(), r.original_posture.Accuracy());
}

TEST(PeoplePhotosTest, ShirtColourFamilyIsRightForAtLeast85PercentOfPeople) {
  const Results& r = AllResults();
  ASSERT_GE(r.shirt.scored(), 15) << "labels/people.txt lost shirts";
  EXPECT_GE(r.shirt.Accuracy(), 0.85) << r.shirt.right() << "/" << r.shirt.scored();
}

}  // namespace
}  // namespace pmf::pipeline
