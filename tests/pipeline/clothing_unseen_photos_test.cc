// Shirt and trouser colour families of people in photos the colour stage was
// not tuned on (labels/clothing_unseen.txt: dim flash photos, a dim office,
// a sunlit court, an overcast forecourt), through the whole pipeline with the
// real pose model. Prints each half's accuracy and confusion by colour family
// (half A is the tuning half, B is held out) and asserts what each reached.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "confusion.h"
#include "people_labels.h"
#include "pmf/core/person.h"
#include "pmf/pipeline/pipeline.h"

namespace pmf::pipeline {
namespace {

using testing::Confusion;

// A labelled box and a detected person's box overlapping less than this are
// different people (the labels were drawn from the pose stage's boxes, so the
// same person overlaps far more).
constexpr double kMinMatchIou = 0.3;

struct GarmentLabel {
  std::vector<color::ColorFamily> families;  // any of them is right; empty = not labelled
  std::string Row() const {
    std::string row;
    for (color::ColorFamily f : families) {
      if (!row.empty()) row += '|';
      row += FamilyName(f);
    }
    return row;
  }
};

struct ClothingLabel {
  char half = 'A';
  std::string file;  // under core::DataDir()
  int frame = -1;    // of a video; -1 = a still
  core::Box box;     // [px]
  GarmentLabel shirt, trousers;
};

bool ParseFamilies(const std::string& text, GarmentLabel* garment) {
  if (text == "-") return true;
  std::stringstream parts(text);
  std::string name;
  while (std::getline(parts, name, '|')) {
    color::ColorFamily family;
    if (!color::FamilyFromName(name, &family)) return false;
    garment->families.push_back(family);
  }
  return !garment->families.empty();
}

// "<half> <file>[@frame] <x> <y> <w> <h> shirt <families> trousers <families>".
std::vector<ClothingLabel> LoadLabels(const std::string& path, std::vector<std::string>* errors) {
  std::vector<ClothingLabel> labels;
  std::ifstream in(path);
  if (!in) errors->push_back("cannot read " + path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream fields(line);
    ClothingLabel label;
    std::string half, file, shirt_word, shirt, trousers_word, trousers;
    fields >> half >> file >> label.box.x >> label.box.y >> label.box.width >> label.box.height >>
        shirt_word >> shirt >> trousers_word >> trousers;
    const bool ok = fields && (half == "A" || half == "B") && shirt_word == "shirt" &&
                    trousers_word == "trousers" && ParseFamilies(shirt, &label.shirt) &&
                    ParseFamilies(trousers, &label.trousers);
    if (!ok) {
      errors->push_back(path + ":" + std::to_string(number) + ": cannot parse: " + line);
      continue;
    }
    label.half = half[0];
    const auto at = file.find('@');
    label.file = file.substr(0, at);
    if (at != std::string::npos) label.frame = std::stoi(file.substr(at + 1));
    labels.push_back(std::move(label));
  }
  return labels;
}

std::vector<std::string> FamilyColumns() {
  std::vector<std::string> columns;
  for (color::ColorFamily f : color::AllColorFamilies()) columns.emplace_back(FamilyName(f));
  columns.push_back("missed");
  return columns;
}

struct HalfResults {
  Confusion shirt, trousers, both;
};

struct Results {
  std::map<char, HalfResults> halves;
  std::vector<std::string> errors;
};

// Scores one garment into its own table (`table`) and the half's combined one.
void Score(const GarmentLabel& label, const std::optional<color::ClothingColors>& found,
           const char* garment, const std::string& where, Confusion& table, HalfResults& half) {
  if (label.families.empty()) return;
  if (!found || found->colors.empty()) {
    table.Add(label.Row(), "missed", false);
    half.both.Add(label.Row(), "missed", false);
    std::printf("  %-8s %-40s %-18s missed  <- wrong\n", garment, where.c_str(),
                label.Row().c_str());
    return;
  }
  const color::NamedColor& main = found->colors.front();
  const bool right = std::ranges::find(label.families, main.family) != label.families.end();
  table.Add(label.Row(), std::string(FamilyName(main.family)), right);
  half.both.Add(label.Row(), std::string(FamilyName(main.family)), right);
  std::string said;
  for (const color::NamedColor& c : found->colors) {
    said += c.name + " " + std::to_string(static_cast<int>(100 * c.fraction + 0.5f)) + "% (" +
            std::to_string(c.rgb[0]) + "," + std::to_string(c.rgb[1]) + "," +
            std::to_string(c.rgb[2]) + "), ";
  }
  const core::Box& roi = found->roi;
  std::printf("  %-8s %-40s %-18s region %.0f,%.0f %.0fx%.0f said %s%s\n", garment, where.c_str(),
              label.Row().c_str(), roi.x, roi.y, roi.width, roi.height, said.c_str(),
              right ? "" : "  <- wrong");
}

const Results& AllResults() {
  static const Results* results = [] {
    auto* r = new Results;
    const std::vector<ClothingLabel> labels = LoadLabels(PMF_CLOTHING_LABELS, &r->errors);
    auto pipeline = Pipeline::Create(PipelineConfig{});
    if (!pipeline.ok()) {
      r->errors.push_back(pipeline.status().ToString() + " (run scripts/setup)");
      return r;
    }
    std::map<std::pair<std::string, int>, std::optional<FrameAnalysis>> analyses;
    for (const ClothingLabel& label : labels) {
      auto& analysis = analyses[{label.file, label.frame}];
      if (!analysis) {
        testing::ImageLabel image_label;
        image_label.file = label.file;
        image_label.frame = label.frame;
        auto image = testing::LoadLabelledImage(image_label);
        if (!image.ok()) {
          r->errors.push_back(image.status().ToString());
          continue;
        }
        auto analyzed = (*pipeline)->Analyze(*image);
        if (!analyzed.ok()) {
          r->errors.push_back(label.file + ": " + analyzed.status().ToString());
          continue;
        }
        analysis = std::move(*analyzed);
      }
      const PersonAnalysis* found = nullptr;
      double best_iou = kMinMatchIou;
      for (const PersonAnalysis& person : analysis->people) {
        const double iou = core::IntersectionOverUnion(person.body.bbox, label.box);
        if (iou >= best_iou) {
          best_iou = iou;
          found = &person;
        }
      }
      std::ostringstream where_text;
      where_text << label.half << ' ' << label.file;
      if (label.frame >= 0) where_text << '@' << label.frame;
      where_text << ' ' << static_cast<int>(label.box.x) << ',' << static_cast<int>(label.box.y);
      const std::string where = where_text.str();
      HalfResults& half = r->halves[label.half];
      static const std::optional<color::ClothingColors> kNone;
      Score(label.shirt, found ? found->shirt : kNone, "shirt", where, half.shirt, half);
      Score(label.trousers, found ? found->trousers : kNone, "trousers", where, half.trousers,
            half);
    }
    const std::vector<std::string> columns = FamilyColumns();
    for (const auto& [name, half] : r->halves) {
      const std::string title =
          std::string("half ") + name + (name == 'A' ? " (tuning)" : " (held out)");
      half.shirt.Print((title + ", shirt").c_str(), columns);
      half.trousers.Print((title + ", trousers").c_str(), columns);
      half.both.Print((title + ", shirt and trousers").c_str(), columns);
    }
    return r;
  }();
  return *results;
}

TEST(ClothingUnseenPhotosTest, EveryLabelParsesAndEveryImageRuns) {
  for (const std::string& error : AllResults().errors) ADD_FAILURE() << error;
}

// Issue 21 asks for 85 % on the held-out half; measured 82.3 % (51/62) with
// the white point and the shadowed hue (docs/clothing.md, "What still
// fails"). The floors sit one or two garments under what was reached, so a
// regression fails the test.
constexpr double kHeldOutFloor = 0.80;
// Half A, the tuning half, was at 78.9 % (60/76).
constexpr double kTuningFloor = 0.76;

TEST(ClothingUnseenPhotosTest, HeldOutColourFamilyAccuracyHoldsWhatWasReached) {
  const Results& r = AllResults();
  ASSERT_TRUE(r.halves.contains('B'));
  const Confusion& held_out = r.halves.at('B').both;
  ASSERT_GE(held_out.scored(), 60) << "labels/clothing_unseen.txt lost garments";
  EXPECT_GE(held_out.Accuracy(), kHeldOutFloor) << held_out.right() << "/" << held_out.scored();
}

TEST(ClothingUnseenPhotosTest, TuningHalfAccuracyHoldsWhatWasReached) {
  const Results& r = AllResults();
  ASSERT_TRUE(r.halves.contains('A'));
  const Confusion& tuning = r.halves.at('A').both;
  ASSERT_GE(tuning.scored(), 70) << "labels/clothing_unseen.txt lost garments";
  EXPECT_GE(tuning.Accuracy(), kTuningFloor) << tuning.right() << "/" << tuning.scored();
}

}  // namespace
}  // namespace pmf::pipeline
