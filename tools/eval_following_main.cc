// pmf-eval-following: the SIFT identifier (modules/target_id) on real
// footage, printed as paper 000's Table 1 shape per distance band and half.
//
//   pmf-eval-following [--labels FILE] [--video FILE] [--threshold-fraction F]
//                      [--min-threshold N]
//
// The set is tools/labels/vtest_walkers.txt (how it was labelled and split is
// written at its top). Per walk (tracklet) the model is built from the frames
// within 3 frames of its largest box, as a short "turn" with no depth (the
// whole box is foreground). Every labelled frame of the same walk at least
// kMinFramesApart away is a target appearance; the other walkers labelled in
// that frame are strangers. All of them are the candidates of one Identify
// call, the target's distance standing for the model at 1 m:
//   distance = model_distance_m x (model box height / candidate box height),
// so a person half as tall as in the model is "at 2 m". A target appearance
// counts as accepted when Identify chooses it; a stranger counts as a false
// accept when its score is >= 1 (it would be chosen over nobody).
//
// The photo strangers of tests/target_id/labels/appearances.txt (six people in
// other scenes) are tried against every model too, at the distance of their
// height ratio.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "pmf/following/clothing.h"
#include "pmf/pipeline/pipeline.h"
#include "pmf/target_id/appearance_model.h"
#include "pmf/target_id/identifier.h"

namespace {

using pmf::core::Box;
using pmf::following::SeenPerson;
using pmf::target_id::AppearanceModel;
using pmf::target_id::AppearanceModelConfig;
using pmf::target_id::Candidate;
using pmf::target_id::ClothingSignature;
using pmf::target_id::Identifier;
using pmf::target_id::TurnFrame;

// Frames this near the model's are nearly the same picture: not tested.
constexpr int kMinFramesApart = 12;
// Model frames: the largest box and the labelled frames this near it.
constexpr int kModelFramesAround = 3;
// Half A: walks whose largest box comes before this frame (the split in the
// label file's header).
constexpr int kSplitFrame = 400;

struct Label {
  std::string walker;
  int frame = 0;
  Box box;
};

struct Band {
  const char* name;
  double lo, hi;  // [m] equivalent distance
};
constexpr Band kBands[] = {{"1.0-1.5 m", 0.0, 1.5},
                           {"1.5-2.0 m", 1.5, 2.0},
                           {"2.0-3.0 m", 2.0, 3.0},
                           {"3.0-5.0 m", 3.0, 1e9}};

struct Tally {
  int targets = 0, accepted = 0, strangers = 0, false_accepts = 0;
};

int BandOf(double distance_m) {
  for (int b = 0; b < 4; ++b) {
    if (distance_m >= kBands[b].lo && distance_m < kBands[b].hi) return b;
  }
  return 3;
}

std::vector<Label> ReadLabels(const std::string& file) {
  std::ifstream in(file);
  std::vector<Label> labels;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Label l;
    fields >> l.walker >> l.frame >> l.box.x >> l.box.y >> l.box.width >> l.box.height;
    if (fields) labels.push_back(l);
  }
  return labels;
}

struct PhotoStranger {
  cv::Mat bgr;
  Box box;
  ClothingSignature clothing;
};

// The clothing of the person found in the photo whose box holds most of
// `box` (the photo labels are clothing crops, not whole people).
ClothingSignature ClothingAround(const std::vector<SeenPerson>& people, const Box& box) {
  const ClothingSignature* best = nullptr;
  double best_share = 0.5;
  for (const SeenPerson& p : people) {
    const double x0 = std::max(p.box.x, box.x), y0 = std::max(p.box.y, box.y);
    const double x1 = std::min(p.box.x + p.box.width, box.x + box.width);
    const double y1 = std::min(p.box.y + p.box.height, box.y + box.height);
    const double share = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0) /
                         (static_cast<double>(box.width) * box.height);
    if (share > best_share) best_share = share, best = &p.clothing;
  }
  return best ? *best : ClothingSignature{};
}

std::vector<PhotoStranger> ReadPhotoStrangers(const std::string& file) {
  std::ifstream in(file);
  std::vector<PhotoStranger> strangers;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string kind, name, path;
    Box box;
    if (!(fields >> kind >> name >> path >> box.x >> box.y >> box.width >> box.height)) continue;
    if (kind != "appearance") continue;
    cv::Mat bgr = cv::imread((pmf::core::DataDir() / path).string(), cv::IMREAD_COLOR);
    if (!bgr.empty()) strangers.push_back({bgr, box, {}});
  }
  return strangers;
}

void PrintTable(const char* title, const std::map<int, Tally>& tallies) {
  std::printf("%s\n", title);
  std::printf("  %-10s | %8s %9s | %9s %12s\n", "distance", "targets", "accepted", "strangers",
              "false acc.");
  Tally all;
  for (int b = 0; b < 4; ++b) {
    auto it = tallies.find(b);
    const Tally t = it == tallies.end() ? Tally{} : it->second;
    all.targets += t.targets;
    all.accepted += t.accepted;
    all.strangers += t.strangers;
    all.false_accepts += t.false_accepts;
    std::printf("  %-10s | %8d %8.1f%% | %9d %11.2f%%\n", kBands[b].name, t.targets,
                t.targets ? 100.0 * t.accepted / t.targets : 0.0, t.strangers,
                t.strangers ? 100.0 * t.false_accepts / t.strangers : 0.0);
  }
  std::printf("  %-10s | %8d %8.1f%% | %9d %11.2f%%\n", "all", all.targets,
              all.targets ? 100.0 * all.accepted / all.targets : 0.0, all.strangers,
              all.strangers ? 100.0 * all.false_accepts / all.strangers : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string labels_file = PMF_EVAL_LABELS;
  std::string photo_labels = PMF_EVAL_PHOTO_LABELS;
  std::string video = (pmf::core::DataDir() / "opencv" / "vtest.avi").string();
  AppearanceModelConfig config;
  pmf::target_id::IdentifierConfig identifier_config;
  bool use_clothing = true;
  std::FILE* dump = nullptr;  // --dump FILE: one row per scored candidate, for fitting
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--labels") {
      labels_file = argv[i + 1];
    } else if (arg == "--video") {
      video = argv[i + 1];
    } else if (arg == "--threshold-fraction") {
      config.threshold_fraction = std::stod(argv[i + 1]);
    } else if (arg == "--min-threshold") {
      config.min_threshold = std::stod(argv[i + 1]);
    } else if (arg == "--dump") {
      dump = std::fopen(argv[i + 1], "w");
      if (dump == nullptr) {
        std::fprintf(stderr, "pmf-eval-following: cannot write %s\n", argv[i + 1]);
        return 1;
      }
      std::fprintf(dump, "half,walk,frame,distance_m,is_target,sift_score,clothing_distance\n");
    } else if (arg == "--clothing") {
      use_clothing = std::string(argv[i + 1]) != "off";
    } else if (arg == "--colour-veto-de") {
      identifier_config.colour_veto_de = std::stod(argv[i + 1]);
    } else if (arg == "--colour-match-de") {
      identifier_config.colour_match_de = std::stod(argv[i + 1]);
    } else if (arg == "--colour-weight") {
      identifier_config.colour_weight = std::stod(argv[i + 1]);
    } else {
      std::fprintf(stderr,
                   "usage: pmf-eval-following [--labels FILE] [--video FILE] "
                   "[--threshold-fraction F] [--min-threshold N] [--clothing on|off] "
                   "[--colour-veto-de DE] [--colour-match-de DE] [--colour-weight W]\n");
      return 2;
    }
  }
  const std::vector<Label> labels = ReadLabels(labels_file);
  if (labels.empty()) {
    std::fprintf(stderr, "pmf-eval-following: no labels in %s\n", labels_file.c_str());
    return 1;
  }
  std::map<int, cv::Mat> frames;
  for (const Label& l : labels) frames[l.frame];
  cv::VideoCapture capture(video);
  if (!capture.isOpened()) {
    std::fprintf(stderr, "pmf-eval-following: cannot open %s (run scripts/setup)\n", video.c_str());
    return 1;
  }
  cv::Mat image;
  for (int f = 0; capture.read(image); ++f) {
    auto it = frames.find(f);
    if (it != frames.end()) it->second = image.clone();
  }
  std::map<std::string, std::vector<Label>> walks;
  std::map<int, std::vector<Label>> by_frame;
  for (const Label& l : labels) {
    walks[l.walker].push_back(l);
    by_frame[l.frame].push_back(l);
  }
  std::vector<PhotoStranger> photo_strangers = ReadPhotoStrangers(photo_labels);

  // Clothing colours of every labelled person (the pipeline's pose and
  // clothing stages on the frame, matched to the label by box overlap).
  std::map<std::pair<int, std::string>, ClothingSignature> clothing;
  if (use_clothing) {
    auto pipeline = pmf::pipeline::Pipeline::Create(pmf::pipeline::PipelineConfig{});
    if (!pipeline.ok()) {
      std::fprintf(stderr, "pmf-eval-following: %s (run scripts/setup)\n",
                   std::string(pipeline.status().message()).c_str());
      return 1;
    }
    for (const auto& [frame, labelled] : by_frame) {
      auto people = pmf::following::FindPeople(**pipeline, frames[frame]);
      if (!people.ok()) continue;
      for (const Label& l : labelled) {
        clothing[{frame, l.walker}] = pmf::following::ClothingInBox(*people, l.box);
      }
    }
    for (PhotoStranger& stranger : photo_strangers) {
      auto people = pmf::following::FindPeople(**pipeline, stranger.bgr);
      if (people.ok()) stranger.clothing = ClothingAround(*people, stranger.box);
    }
  }

  for (const auto& valid : {config.Validate(), identifier_config.Validate()}) {
    if (!valid.ok()) {
      std::fprintf(stderr, "pmf-eval-following: %s\n", std::string(valid.message()).c_str());
      return 2;
    }
  }
  std::map<int, Tally> tallies[2];  // half A, half B
  int models[2] = {0, 0}, no_model[2] = {0, 0};
  for (const auto& [walker, walk] : walks) {
    const Label& largest = *std::max_element(
        walk.begin(), walk.end(), [](auto& a, auto& b) { return a.box.height < b.box.height; });
    const int half = largest.frame < kSplitFrame ? 0 : 1;
    std::vector<TurnFrame> turn;
    for (const Label& l : walk) {
      if (std::abs(l.frame - largest.frame) <= kModelFramesAround) {
        turn.push_back({frames[l.frame], cv::Mat(), l.box});
      }
    }
    const double model_height = largest.box.height;
    auto distance_of = [&](const Box& box) {
      return config.model_distance_m * model_height / std::max(1.0f, box.height);
    };
    auto built = AppearanceModel::Build(turn, config);
    if (!built.ok()) {
      // Too little texture for a model: every appearance of the walk is missed.
      ++no_model[half];
      for (const Label& target : walk) {
        if (std::abs(target.frame - largest.frame) >= kMinFramesApart) {
          ++tallies[half][BandOf(distance_of(target.box))].targets;
        }
      }
      continue;
    }
    ++models[half];
    ClothingSignature model_clothing;
    for (const Label& l : walk) {
      if (std::abs(l.frame - largest.frame) <= kModelFramesAround) {
        pmf::target_id::PoolSignature(clothing[{l.frame, l.walker}], 64, &model_clothing);
      }
    }
    built->set_clothing(model_clothing);
    auto model = std::make_shared<const AppearanceModel>(*std::move(built));
    for (const Label& target : walk) {
      if (std::abs(target.frame - largest.frame) < kMinFramesApart) continue;
      std::vector<Candidate> candidates;
      std::vector<bool> is_target;
      for (const Label& other : by_frame[target.frame]) {
        candidates.push_back(
            {other.box, distance_of(other.box), clothing[{other.frame, other.walker}]});
        is_target.push_back(other.walker == walker);
      }
      Identifier identifier(model, identifier_config);  // each frame on its own: no memory
      auto result = identifier.Identify(frames[target.frame], cv::Mat(), candidates);
      if (!result.ok()) {
        std::fprintf(stderr, "%s frame %d: %s\n", walker.c_str(), target.frame,
                     std::string(result.status().message()).c_str());
        return 1;
      }
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        if (dump != nullptr) {
          const auto& score = result->scores[c];
          std::fprintf(dump, "%c,%s,%d,%.3f,%d,%.4f,%.3f\n", "AB"[half], walker.c_str(),
                       target.frame, candidates[c].distance_m, is_target[c] ? 1 : 0,
                       score.sift_score, score.clothing_distance ? *score.clothing_distance : -1.0);
        }
        Tally& t = tallies[half][BandOf(candidates[c].distance_m)];
        if (is_target[c]) {
          ++t.targets;
          if (result->target == static_cast<int>(c)) ++t.accepted;
        } else {
          ++t.strangers;
          if (result->scores[c].score >= 1.0) ++t.false_accepts;
        }
      }
    }
    for (const PhotoStranger& stranger : photo_strangers) {
      const std::vector<Candidate> one = {
          {stranger.box, distance_of(stranger.box), stranger.clothing}};
      Identifier identifier(model, identifier_config);
      auto result = identifier.Identify(stranger.bgr, cv::Mat(), one);
      if (!result.ok()) continue;
      if (dump != nullptr) {
        const auto& score = result->scores[0];
        std::fprintf(dump, "%c,%s,-1,%.3f,0,%.4f,%.3f\n", "AB"[half], walker.c_str(),
                     one[0].distance_m, score.sift_score,
                     score.clothing_distance ? *score.clothing_distance : -1.0);
      }
      Tally& t = tallies[half][BandOf(one[0].distance_m)];
      ++t.strangers;
      if (result->scores[0].score >= 1.0) ++t.false_accepts;
    }
  }
  std::printf(
      "pmf-eval-following: %zu labelled appearances, %zu walks; models built: A %d "
      "(%d without %d SIFT features), B %d (%d without)\n",
      labels.size(), walks.size(), models[0], no_model[0], config.min_features, models[1],
      no_model[1]);
  PrintTable("half A (tuning)", tallies[0]);
  PrintTable("half B (held out)", tallies[1]);
  if (dump != nullptr) std::fclose(dump);
  return 0;
}
