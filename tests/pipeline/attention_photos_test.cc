// Attention (social/attention.h, head_orientation.h) of the people in real
// photos through the whole pipeline with the real pose model and face mesh,
// against labels/attention.txt (issue 10's label: the eyes look into the
// camera): prints each person's score and a confusion table per set of
// photos, and asserts that no set falls below a floor a little under what was
// measured. Since issue 21 attending is where the head points (the face
// mesh), not the keypoint cues: the set the keypoint constants were chosen on
// 33/44 (75.0 %; 39/44 with the keypoint cues), the held-out set 14/17
// (82.4 %; 12/17), all 47/61 (77.0 %; 51/61). Kept for the record: the eyes'
// direction is not what attending measures now (labels/head_orientation.txt
// and its test are; docs/social.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "nearest_nose.h"
#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

// [share right] per set: one person fewer right than measured still passes
// each floor (two for "all"), one more fails it (measured with the head
// orientation's two mesh passes: fitted 34/44, held-out 15/17, all 49/61).
const std::map<std::string, double> kMinAccuracy = {
    {"fitted", 0.74}, {"held-out", 0.80}, {"all", 0.76}};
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
  std::string set;  // "fitted" (the constants were chosen on it) or "held-out"
  std::vector<Looker> people;
};

// The confusion table of one set of photos.
struct Tally {
  int cells[2][3] = {};  // [looking, looking away][attending, not attending, not found]
  void Add(bool looking, int column) { ++cells[looking ? 0 : 1][column]; }
  int Right() const { return cells[0][0] + cells[1][1]; }
  int Total() const {
    int total = 0;
    for (const auto& row : cells) total += row[0] + row[1] + row[2];
    return total;
  }
  double Accuracy() const { return Total() == 0 ? 0.0 : static_cast<double>(Right()) / Total(); }
  void Print(const std::string& set) const {
    std::printf("attention, %s: %d/%d right (%.1f %%)\n%-22s%12s%16s%12s\n", set.c_str(), Right(),
                Total(), 100.0 * Accuracy(), "", "attending", "not attending", "not found");
    std::printf("%-22s%12d%16d%12d\n%-22s%12d%16d%12d\n", "looking at the camera", cells[0][0],
                cells[0][1], cells[0][2], "looking away", cells[1][0], cells[1][1], cells[1][2]);
  }
};

std::vector<Photo> LoadLabels(const std::string& path) {
  std::ifstream in(path);
  std::vector<Photo> photos;
  std::string line, set = "fitted";
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind) || kind[0] == '#') continue;
    if (kind == "set") {
      words >> set;
    } else if (kind == "image") {
      photos.emplace_back().set = set;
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
  std::map<std::string, Tally> tallies;  // per set, and "all"
  for (const Photo& photo : photos) {
    const cv::Mat image = cv::imread((core::DataDir() / photo.file).string());
    ASSERT_FALSE(image.empty()) << photo.file << ": run scripts/setup";
    auto analysis = (*pipeline)->Analyze(image, options);
    ASSERT_TRUE(analysis.ok()) << analysis.status();
    const double tolerance = kMatchTolerance * std::max(image.cols, image.rows);
    std::vector<bool> labelled(analysis->people.size(), false);
    for (const Looker& looker : photo.people) {
      const int found = testing::NearestNose(*analysis, looker.nose, tolerance);
      const std::optional<social::Attention>& attention =
          found < 0 ? std::nullopt : analysis->people[found].attention;
      if (found >= 0) labelled[found] = true;
      const int column = found < 0 ? 2 : (attention && attention->attending ? 0 : 1);
      tallies[photo.set].Add(looker.looking, column);
      tallies["all"].Add(looker.looking, column);
      const bool correct = column != 2 && (column == 0) == looker.looking;
      std::printf("  %-8s %-26s (%4.0f, %4.0f) %-3s score %.2f%s %s\n", photo.set.c_str(),
                  photo.file.c_str(), looker.nose.x, looker.nose.y, looker.looking ? "yes" : "no",
                  attention ? attention->score : 0.0, correct ? "" : "  <- wrong",
                  looker.note.c_str());
    }
    // For whoever adds labels: the people found that no label names.
    for (std::size_t i = 0; i < analysis->people.size(); ++i) {
      if (labelled[i]) continue;
      const core::Keypoint& nose = analysis->people[i].body.at(core::KeypointId::kNose);
      const std::optional<social::Attention>& attention = analysis->people[i].attention;
      std::printf("  %-8s %-26s (%4.0f, %4.0f) not labelled, score %.2f\n", photo.set.c_str(),
                  photo.file.c_str(), nose.x, nose.y, attention ? attention->score : 0.0);
    }
  }
  for (const auto& [set, tally] : tallies) tally.Print(set);
  for (const auto& [set, floor] : kMinAccuracy) {
    EXPECT_GE(tallies[set].Accuracy(), floor) << set;
  }
}

}  // namespace
}  // namespace pmf::pipeline
