// A confusion table for the labelled-photo tests: rows are what a person sees,
// columns what pmf said, with the share of right answers.
#pragma once

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace pmf::pipeline::testing {

class Confusion {
 public:
  void Add(const std::string& truth, const std::string& said, bool right) {
    ++cells_[truth][said];
    ++scored_;
    if (right) ++right_;
  }
  double Accuracy() const { return scored_ == 0 ? 0.0 : static_cast<double>(right_) / scored_; }
  int scored() const { return scored_; }
  int right() const { return right_; }

  // Only the columns in `columns`, in that order; rows sorted by name.
  void Print(const char* title, const std::vector<std::string>& columns) const {
    std::printf("%s: %d/%d right (%.1f %%)\n  %-22s", title, right_, scored_, 100 * Accuracy(), "");
    for (const auto& c : columns) std::printf("%8s", c.c_str());
    std::printf("\n");
    for (const auto& [truth, row] : cells_) {
      std::printf("  %-22s", truth.c_str());
      for (const auto& c : columns) {
        const auto it = row.find(c);
        std::printf("%8d", it == row.end() ? 0 : it->second);
      }
      std::printf("\n");
    }
  }

 private:
  std::map<std::string, std::map<std::string, int>> cells_;
  int scored_ = 0;
  int right_ = 0;
};

}  // namespace pmf::pipeline::testing
