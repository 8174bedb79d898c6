// labels/stereo.txt (what OpenCV's stereo sample images are: the aloe pair
// with its ground truth, the chessboard and its pairs) and the data files it
// names, for stereo_depth_test.cc and stereo_calibration_test.cc.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"

namespace pmf::follow::testing {

// tests/follow/labels, by absolute path from CMake (not __FILE__: ccache
// rewrites source paths relative to the build dir, and the tests run in
// another dir).
inline std::filesystem::path LabelsDir() { return PMF_FOLLOW_LABELS_DIR; }

struct StereoLabels {
  std::string aloe_left, aloe_right, aloe_gt;
  double aloe_gt_scale = 0.0;  // GT pixel value per px of disparity
  cv::Size board;              // inner corners
  double square_m = 0.0;
  std::vector<std::pair<std::string, std::string>> pairs;  // left, right chessboard files
};

inline const StereoLabels& Labels() {
  static const StereoLabels labels = [] {
    StereoLabels l;
    const auto path = LabelsDir() / "stereo.txt";
    std::ifstream file(path);
    EXPECT_TRUE(file) << "cannot read " << path;
    std::string line;
    while (std::getline(file, line)) {
      std::istringstream words(line);
      std::string kind;
      if (!(words >> kind) || kind[0] == '#') continue;
      if (kind == "aloe") {
        words >> l.aloe_left >> l.aloe_right >> l.aloe_gt >> l.aloe_gt_scale;
      } else if (kind == "board") {
        words >> l.board.width >> l.board.height >> l.square_m;
      } else if (kind == "pair") {
        std::pair<std::string, std::string> pair;
        words >> pair.first >> pair.second;
        l.pairs.push_back(pair);
      }
      EXPECT_FALSE(words.fail()) << path << ": bad line: " << line;
    }
    return l;
  }();
  return labels;
}

inline cv::Mat ReadData(const std::string& file, int flags) {
  const std::string path = (core::DataDir() / file).string();
  cv::Mat image = cv::imread(path, flags);
  EXPECT_FALSE(image.empty()) << "missing test image " << path << "; run scripts/setup";
  return image;
}

}  // namespace pmf::follow::testing
