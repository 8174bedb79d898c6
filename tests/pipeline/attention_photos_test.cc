// Attention (geometry/attention.h) of the people in real photos through the
// whole pipeline with the real pose model, against labels/attention.txt:
// prints the confusion table and each person's score; asserts the measured
// accuracy (39 of 44 when the constants were set) does not fall below 85 %.
// The bar is 90 %: not reached by head keypoints alone (docs/social.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

constexpr double kMinAccuracy = 0.85;
// A labelled nose further than this share of the image's longer side from
// every detected nose counts as a person not found (scored wrong).
constexpr double kMatchTolerance = 0.05;

struct Looker {
  cv::Point2f nose;
  bool looking = false;
  std::string note;
};
struct Photo {
  std::string file;
  std::vector<Looker> people;
};

std::vector<Photo> LoadLabels(const std::string& path) {
  std::ifstream in(path);
  std::vector<Photo> photos;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind) || kind[0] == '#') continue;
    if (kind == "image") {
      photos.push_back({});
      words >> photos.back().file;
    } else if (kind == "person" && !photos.empty()) {
      Looker looker;
      std::string nose_word, looking_word, answer;
      words >> nose_word >> looker.nose.x >> looker.nose.y >> looking_word >> answer;
      looker.looking = answer == "yes";
      std::getline(words, looker.note);
      photos.back().people.push_back(looker);
    }
  }
  return photos;
}

TEST(AttentionPhotosTest, PeopleLookingAtTheCameraAreAttending) {
  const std::vector<Photo> photos = LoadLabels(PMF_ATTENTION_LABELS);
  ASSERT_FALSE(photos.empty()) << PMF_ATTENTION_LABELS;
  auto pipeline = Pipeline::Create(PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  AnalyzeOptions options;
  options.features = {.position = false,
                      .posture = false,
                      .gestures = false,
                      .clothing = false,
                      .face = false,
                      .social = true};
  int cells[2][3] = {};  // [looking][attending, not attending, not found]
  int right = 0, scored = 0;
  for (const Photo& photo : photos) {
    const cv::Mat image = cv::imread((core::DataDir() / photo.file).string());
    ASSERT_FALSE(image.empty()) << photo.file << ": run scripts/setup";
    auto analysis = (*pipeline)->Analyze(image, options);
    ASSERT_TRUE(analysis.ok()) << analysis.status();
    const double tolerance = kMatchTolerance * std::max(image.cols, image.rows);
    for (const Looker& looker : photo.people) {
      const PersonAnalysis* found = nullptr;
      double nearest = tolerance;
      for (const PersonAnalysis& person : analysis->people) {
        const core::Keypoint& nose = person.body.at(core::KeypointId::kNose);
        const double d = std::hypot(nose.x - looker.nose.x, nose.y - looker.nose.y);
        if (d <= nearest) {
          nearest = d;
          found = &person;
        }
      }
      const int column =
          found == nullptr ? 2 : (found->attention && found->attention->attending ? 0 : 1);
      ++cells[looker.looking ? 0 : 1][column];
      const bool correct = column != 2 && (column == 0) == looker.looking;
      right += correct;
      ++scored;
      std::printf("  %-24s (%4.0f, %4.0f) %-3s score %.2f%s %s\n", photo.file.c_str(),
                  looker.nose.x, looker.nose.y, looker.looking ? "yes" : "no",
                  found && found->attention ? found->attention->score : 0.0,
                  correct ? "" : "  <- wrong", looker.note.c_str());
    }
  }
  const double accuracy = static_cast<double>(right) / scored;
  std::printf("attention: %d/%d right (%.1f %%)\n%-22s%12s%16s%12s\n", right, scored,
              100.0 * accuracy, "", "attending", "not attending", "not found");
  std::printf("%-22s%12d%16d%12d\n%-22s%12d%16d%12d\n", "looking at the camera", cells[0][0],
              cells[0][1], cells[0][2], "looking away", cells[1][0], cells[1][1], cells[1][2]);
  EXPECT_GE(accuracy, kMinAccuracy);
}

}  // namespace
}  // namespace pmf::pipeline
