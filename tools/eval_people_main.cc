// pmf-eval-people: how many of the clearly visible people the pose stages
// find, on the labelled frames of vtest.avi, per half of the set.
//
//   pmf-eval-people [--labels FILE] [--video FILE] [--set KEY=VALUE]...
//                   [--runs N] [--verbose]
//
// The set is tools/labels/vtest_people.txt (frames, the size and hiding rule,
// how it was labelled and the A/B split are written at its top). Each frame
// goes through the real pipeline (pipeline::Pipeline::Analyze, pose stages
// only) with the default config, changed by --set for any number or int key
// of docs/configuration.md (--set pose.far_people_tiles=0 is the pipeline
// without the far-people pass). The matching rule, recall and false people
// are defined in people_found.h. Per half it prints both, the recall per
// labelled height and the median time of the pose stages per frame (--runs
// analyses per frame; on an idle machine only: pmf-bench is the speed
// reference); --verbose lists each miss and false person.
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "people_found.h"
#include "pmf/config/config_fields.h"
#include "pmf/core/paths.h"
#include "pmf/pipeline/pipeline.h"

namespace {

// Sets the keys named in `sets` (key -> text) during a config walk and
// removes each from `sets` as it is set, so what is left is unknown.
class KeySetter final : public pmf::config::ConfigFieldVisitor {
 public:
  explicit KeySetter(std::map<std::string, std::string>& sets) : sets_(sets) {}
  void Int(std::string_view key, int& value) override {
    if (auto v = Take(key)) value = std::stoi(*v);
  }
  void Int64(std::string_view key, std::int64_t& value) override {
    if (auto v = Take(key)) value = std::stoll(*v);
  }
  void Float(std::string_view key, float& value) override {
    if (auto v = Take(key)) value = std::stof(*v);
  }
  void Double(std::string_view key, double& value) override {
    if (auto v = Take(key)) value = std::stod(*v);
  }
  void Bool(std::string_view key, bool& value) override {
    if (auto v = Take(key)) value = *v == "true";
  }
  void Text(std::string_view, std::string&) override {}
  void Path(std::string_view, std::filesystem::path&) override {}
  void Paths(std::string_view, std::map<std::string, std::filesystem::path>&) override {}
  void Doubles(std::string_view, std::vector<double>&) override {}
  void Choice(std::string_view key, std::string& name, std::span<const std::string_view>) override {
    if (auto v = Take(key)) name = *v;
  }

 private:
  std::optional<std::string> Take(std::string_view key) {
    const auto found = sets_.find(std::string(key));
    if (found == sets_.end()) return std::nullopt;
    std::string value = found->second;
    std::printf("  %s = %s\n", found->first.c_str(), value.c_str());
    sets_.erase(found);
    return value;
  }
  std::map<std::string, std::string>& sets_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string labels_file = PMF_EVAL_PEOPLE_LABELS;
  std::string video = (pmf::core::DataDir() / "opencv" / "vtest.avi").string();
  std::map<std::string, std::string> sets;
  int runs = 1;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--labels" && has_value) {
      labels_file = argv[++i];
    } else if (arg == "--video" && has_value) {
      video = argv[++i];
    } else if (arg == "--set" && has_value) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "pmf-eval-people: --set wants KEY=VALUE, got %s\n", kv.c_str());
        return 2;
      }
      sets[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (arg == "--runs" && has_value) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--verbose") {
      verbose = true;
    } else {
      std::fprintf(stderr,
                   "usage: pmf-eval-people [--labels FILE] [--video FILE] [--set KEY=VALUE]... "
                   "[--runs N] [--verbose]\n");
      return 2;
    }
  }
  const auto labels = pmf::eval::ReadPeopleLabels(labels_file);
  if (labels.empty()) {
    std::fprintf(stderr, "pmf-eval-people: no labels in %s\n", labels_file.c_str());
    return 1;
  }
  pmf::pipeline::PipelineConfig config;
  std::printf("config: the defaults, except\n");
  KeySetter setter(sets);
  pmf::config::ConfigFields fields(setter);
  config.VisitFields(fields);
  if (!sets.empty()) {
    std::fprintf(stderr, "pmf-eval-people: unknown key %s\n", sets.begin()->first.c_str());
    return 2;
  }
  auto pipeline = pmf::pipeline::Pipeline::Create(config);
  if (!pipeline.ok()) {
    std::fprintf(stderr, "pmf-eval-people: %s\n", std::string(pipeline.status().message()).c_str());
    return 1;
  }
  const auto halves = pmf::eval::EvaluatePeopleFound(**pipeline, video, labels, runs);
  if (!halves.ok()) {
    std::fprintf(stderr, "pmf-eval-people: %s\n", std::string(halves.status().message()).c_str());
    return 1;
  }
  const char* const names[] = {"half A (frames < 400, tuning)", "half B (frames >= 400, held out)"};
  for (int h = 0; h < 2; ++h) {
    const pmf::eval::PeopleTally& tally = (*halves)[h];
    if (verbose) {
      for (const std::string& note : tally.notes) std::printf("    %s\n", note.c_str());
    }
    std::printf("%s\n", pmf::eval::FormatPeopleTally(names[h], tally).c_str());
  }
  return 0;
}
