// Auto-learned face identities over real group photos (labels/faces.txt),
// through the whole pipeline with the real pose and face models and a fresh
// gallery on disk. Issue 18: one stranger identity was given to two women of
// face-api sample2 (0.59 and 0.55) and then matched people of three other
// photos. Asserts, for each half of the photos and over two passes: no
// identity twice in one photo, no identity on two different people, the
// people a label joins under one identity, and the second pass finding
// everyone under the identity the first pass gave them. Prints the figures.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/face/face_embedder.h"
#include "pmf/face/face_quality.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

// A labelled nose further than this share of the image's longer side from
// every detected nose names nobody.
constexpr double kMatchTolerance = 0.05;

struct Nose {
  std::string file;
  cv::Point2f at;
};
struct Labels {
  std::vector<std::pair<std::string, std::string>> photos;  // (file, half)
  std::vector<std::pair<Nose, Nose>> same, maybe;
};

Labels LoadLabels(const std::string& path) {
  std::ifstream in(path);
  Labels labels;
  std::string line, half = "tuning";
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind) || kind[0] == '#') continue;
    if (kind == "set") {
      words >> half;
    } else if (kind == "image") {
      std::string file;
      words >> file;
      labels.photos.emplace_back(file, half);
    } else if (kind == "same" || kind == "maybe") {
      Nose a, b;
      words >> a.file >> a.at.x >> a.at.y >> b.file >> b.at.x >> b.at.y;
      (kind == "same" ? labels.same : labels.maybe).emplace_back(a, b);
    }
  }
  return labels;
}

// One detected person with a face identity.
struct Face {
  std::string person;  // "<file>#<index>", or the group a label joins it to
  std::string identity_id;
  float distance = 0;
};

// Index of the detected person nearest to `nose`, or -1.
int PersonAt(const FrameAnalysis& analysis, cv::Point2f nose, cv::Size size) {
  double nearest = kMatchTolerance * std::max(size.width, size.height);
  int found = -1;
  for (std::size_t i = 0; i < analysis.people.size(); ++i) {
    const core::Keypoint& detected = analysis.people[i].body.at(core::KeypointId::kNose);
    const double d = std::hypot(detected.x - nose.x, detected.y - nose.y);
    if (d <= nearest) {
      nearest = d;
      found = static_cast<int>(i);
    }
  }
  return found;
}

// The label group ("same3", "maybe1") detected person `index` of `file`
// belongs to, or "" when no label names them.
std::string GroupOf(const Labels& labels, const std::string& file, const FrameAnalysis& analysis,
                    int index, cv::Size size) {
  int group = 0;
  for (const auto* pairs : {&labels.same, &labels.maybe}) {
    for (const auto& [a, b] : *pairs) {
      ++group;
      for (const Nose& nose : {a, b}) {
        if (nose.file == file && PersonAt(analysis, nose.at, size) == index) {
          return (pairs == &labels.same ? "same" : "maybe") + std::to_string(group);
        }
      }
    }
  }
  return "";
}

struct Figures {
  int faces = 0;           // identified faces, both passes
  int twice_in_photo = 0;  // photos where one identity named two faces
  std::set<std::string> identities;
  std::set<std::string> mixed;  // identities naming two different people
  int changed = 0;              // people whose second-pass identity differs
  void Print(const std::string& half) const {
    std::printf(
        "faces, %s: %d identified over two passes, %zu identities, %d photos with an identity "
        "twice, %zu identities on two people, %d people renamed by the second pass\n",
        half.c_str(), faces, identities.size(), twice_in_photo, mixed.size(), changed);
  }
};

TEST(FaceIdentityPhotosTest, AStrangerIdentityStaysWithOnePerson) {
  const Labels labels = LoadLabels(PMF_FACE_LABELS);
  ASSERT_FALSE(labels.photos.empty()) << PMF_FACE_LABELS;
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("pmf_face_photos_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  face_gallery::GalleryConfig gallery_config;
  gallery_config.path = dir / "faces.db";
  auto gallery = face_gallery::Gallery::Open(gallery_config);
  ASSERT_TRUE(gallery.ok()) << gallery.status();
  auto pipeline = Pipeline::Create(PipelineConfig{}, gallery->get());
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  ASSERT_TRUE((*pipeline)->FaceStatus().ok())
      << (*pipeline)->FaceStatus() << " (run scripts/setup)";
  AnalyzeOptions options;
  options.features = {.position = false,
                      .posture = false,
                      .gestures = false,
                      .clothing = false,
                      .face = true,
                      .social = false};

  std::map<std::string, std::string> half_of;              // file -> half
  std::map<std::string, std::vector<Face>> faces_by_file;  // per pass, overwritten
  std::map<std::string, std::string> first_pass;           // person -> identity
  std::map<std::string, Figures> figures;                  // per half
  std::map<std::string, std::set<std::string>> people_of;  // identity -> people
  std::map<std::string, std::string> group_of;             // "<file>#<index>" -> label group
  for (const auto& [file, half] : labels.photos) half_of[file] = half;
  std::map<std::string, std::string> half_of_group;  // a label's group -> its photos' half

  for (int pass = 1; pass <= 2; ++pass) {
    for (const auto& [file, half] : labels.photos) {
      const cv::Mat image = cv::imread((core::DataDir() / file).string());
      ASSERT_FALSE(image.empty()) << file << ": run scripts/setup";
      options.now_ms += 1000;
      auto analysis = (*pipeline)->Analyze(image, options);
      ASSERT_TRUE(analysis.ok()) << analysis.status();
      if (pass == 1) {  // the labels' groups, by detected person
        for (std::size_t i = 0; i < analysis->people.size(); ++i) {
          const std::string group =
              GroupOf(labels, file, *analysis, static_cast<int>(i), image.size());
          if (group.empty()) continue;
          group_of[file + "#" + std::to_string(i)] = group;
          half_of_group[group] = half;
        }
      }
      std::map<std::string, int> named;  // identity -> faces it names in this photo
      for (std::size_t i = 0; i < analysis->people.size(); ++i) {
        const auto& face = analysis->people[i].face;
        if (!face || face->identity_id.empty()) continue;
        std::string person = file + "#" + std::to_string(i);
        if (const auto group = group_of.find(person); group != group_of.end()) {
          person = group->second;
        }
        Figures& f = figures[half];
        ++f.faces;
        f.identities.insert(face->identity_id);
        ++named[face->identity_id];
        people_of[face->identity_id].insert(person);
        std::printf("  pass %d %-26s #%zu %s %s %.2f%s%s\n", pass, file.c_str(), i,
                    face->identity_id.substr(0, 8).c_str(), person.c_str(), face->distance,
                    face->learned_now ? " learned" : "", face->usable ? "" : " unusable");
        if (pass == 1) {
          first_pass.emplace(person, face->identity_id);
        } else if (const auto was = first_pass.find(person);
                   was != first_pass.end() && was->second != face->identity_id) {
          ++f.changed;
        }
      }
      for (const auto& [id, count] : named) {
        if (count > 1) ++figures[half].twice_in_photo;
      }
    }
  }
  // Identities on two people (two "maybe" halves of one group count as one).
  for (const auto& [id, people] : people_of) {
    std::set<std::string> distinct;
    for (const std::string& person : people) distinct.insert(person);
    if (distinct.size() < 2) continue;
    for (const std::string& person : distinct) {
      const auto group = half_of_group.find(person);
      const std::string& half = group != half_of_group.end()
                                    ? group->second
                                    : half_of.at(person.substr(0, person.find('#')));
      figures[half].mixed.insert(id);
      std::printf("  identity %s names %s\n", id.substr(0, 8).c_str(), person.c_str());
    }
  }
  for (const auto& [half, f] : figures) {
    f.Print(half);
    EXPECT_EQ(f.twice_in_photo, 0) << half;
    EXPECT_TRUE(f.mixed.empty()) << half;
    EXPECT_EQ(f.changed, 0) << half;
    EXPECT_GT(f.faces, 0) << half;
  }
  // Both basketball players' faces, a moment apart: one identity each. A
  // group with a face found in both photos has exactly one identity.
  std::map<std::string, std::set<std::string>> identities_of;  // group -> identities
  for (const auto& [id, people] : people_of) {
    for (const std::string& person : people) {
      if (person.starts_with("same")) identities_of[person].insert(id);
    }
  }
  for (const auto& [group, ids] : identities_of) EXPECT_EQ(ids.size(), 1u) << group;
  std::filesystem::remove_all(dir);
}

// The distances behind the gallery's constants: every usable face of the
// photos against every other, same person (a "same" line) or not. Prints,
// per half, how many different-person pairs lie within each distance.
TEST(FaceIdentityPhotosTest, PrintsSameAndDifferentPersonDistances) {
  const Labels labels = LoadLabels(PMF_FACE_LABELS);
  auto pipeline = Pipeline::Create(PipelineConfig{});
  ASSERT_TRUE(pipeline.ok()) << pipeline.status() << " (run scripts/setup)";
  auto embedder = face::FaceEmbedder::Create({});
  ASSERT_TRUE(embedder.ok()) << embedder.status() << " (run scripts/setup)";
  AnalyzeOptions options;
  options.features = {.position = false,
                      .posture = false,
                      .gestures = false,
                      .clothing = false,
                      .face = false,
                      .social = false};
  struct Seen {
    std::string half, person;
    face_gallery::Embedding embedding;
  };
  std::vector<Seen> seen;
  for (const auto& [file, half] : labels.photos) {
    const cv::Mat image = cv::imread((core::DataDir() / file).string());
    ASSERT_FALSE(image.empty()) << file;
    auto analysis = (*pipeline)->Analyze(image, options);
    ASSERT_TRUE(analysis.ok()) << analysis.status();
    std::vector<core::Person> bodies;
    for (const PersonAnalysis& p : analysis->people) bodies.push_back(p.body);
    auto detector = face::CreateFaceDetector({});
    ASSERT_TRUE(detector.ok());
    auto boxes = (*detector)->Detect(image, bodies);
    ASSERT_TRUE(boxes.ok());
    for (const face::FaceBox& box : *boxes) {
      const std::vector<core::Box> one = {box.box};
      auto observed = (*embedder)->EmbedAll(image, one);
      if (!observed.ok() || observed->empty()) continue;
      if (!face::AssessQuality(observed->front(), box.confidence, {}).usable) continue;
      const std::string group = GroupOf(labels, file, *analysis, box.person_index, image.size());
      const std::string person =
          group.empty() ? file + "#" + std::to_string(box.person_index) : group;
      seen.push_back(Seen{half, person, observed->front().embedding});
    }
  }
  const std::vector<float> limits = {0.45f, 0.5f, 0.55f, 0.6f};
  std::map<std::string, std::vector<int>> within;  // half -> different pairs within each limit
  std::map<std::string, int> different;
  std::map<std::string, float> nearest_different;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    for (std::size_t j = i + 1; j < seen.size(); ++j) {
      const float d = face_gallery::Distance(seen[i].embedding, seen[j].embedding);
      const std::string half = seen[i].half == seen[j].half ? seen[i].half : "across";
      if (seen[i].person == seen[j].person) {
        std::printf("  same person %s: %.3f\n", seen[i].person.c_str(), d);
        continue;
      }
      if (seen[i].person.starts_with("maybe") && seen[j].person.starts_with("maybe")) continue;
      auto& counts = within[half];
      counts.resize(limits.size());
      for (std::size_t k = 0; k < limits.size(); ++k) counts[k] += d <= limits[k] ? 1 : 0;
      ++different[half];
      auto [it, inserted] = nearest_different.emplace(half, d);
      if (!inserted) it->second = std::min(it->second, d);
    }
  }
  for (const auto& [half, counts] : within) {
    std::printf("faces, %s: %d different-person pairs, nearest %.3f; within", half.c_str(),
                different[half], nearest_different[half]);
    for (std::size_t k = 0; k < limits.size(); ++k) std::printf(" %.2f: %d", limits[k], counts[k]);
    std::printf("\n");
  }
  EXPECT_GT(seen.size(), 20u);
}

}  // namespace
}  // namespace pmf::pipeline
