// pmf-record-turn: makes the turn folder that `pmf target create NAME DIR` and
// examples/python/follow_target.py --register read (turn_dir.h; docs/following.md,
// "Recording a turn"), from a stereo rig's recording, and a demonstration
// turn from the photos scripts/setup fetched.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/follow/stereo_calibration.h"
#include "stereo_turn.h"
#include "turn_dir.h"
#if PMF_RECORD_TURN_DEMO
#include "demo_turn.h"
#endif

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kUsage =
    "usage: pmf-record-turn calibrate --board COLSxROWS --square-mm MM LEFT_DIR RIGHT_DIR "
    "CALIB.yml\n"
    "         the stereo rig's calibration from chessboard pairs (COLSxROWS inner corners,\n"
    "         MM the side of one square in millimetres)\n"
    "       pmf-record-turn stereo CALIB.yml LEFT_DIR RIGHT_DIR TURN_DIR\n"
    "         a turn recorded with that rig -> TURN_DIR: <stem>.png (the rectified left\n"
    "         image) + <stem>.depth.png (16-bit PNG, millimetres, 0 = no depth) per pair\n"
    "       pmf-record-turn demo OUT_DIR\n"
    "         a demonstration turn from the photos scripts/setup fetched: OUT_DIR/turn,\n"
    "         OUT_DIR/stereo/{left,right,calibration.yml}, OUT_DIR/scene\n"
    "  LEFT_DIR, RIGHT_DIR: the raw images (*.png, *.jpg) of the left and right camera;\n"
    "  the n-th image of one pairs with the n-th of the other, in name order.\n";

// A failed conversion: one line (OpenCV's messages end in a newline), exit 1.
int Fail(std::string message) {
  while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back()))) {
    message.pop_back();
  }
  std::fprintf(stderr, "pmf-record-turn: %s\n", message.c_str());
  return 1;
}

// Bad arguments: one line, exit 2.
int Usage(const std::string& problem) {
  std::fprintf(stderr, "pmf-record-turn: %s (pmf-record-turn --help: usage)\n", problem.c_str());
  return 2;
}

int Stereo(const std::vector<std::string>& words) {
  if (words.size() != 4) return Usage("stereo takes CALIB.yml LEFT_DIR RIGHT_DIR TURN_DIR");
  const auto summary = pmf::tools::ConvertStereoTurn(words[0], words[1], words[2], words[3]);
  if (!summary.ok()) return Fail(std::string(summary.status().message()));
  std::printf("%d frames in %s, %.0f %% of the pixels with depth\n", summary->frames,
              words[3].c_str(), 100.0 * summary->known_depth_share);
  return 0;
}

struct Board {
  cv::Size inner_corners;
  double square_m = 0.0;
};

// "--board 9x6 --square-mm 25" out of `words`; an error message or "".
std::string TakeBoard(std::vector<std::string>* words, Board* board) {
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < words->size(); ++i) {
    const std::string& word = (*words)[i];
    if (word != "--board" && word != "--square-mm") {
      if (word.rfind("--", 0) == 0) return "unknown option '" + word + "'";
      rest.push_back(word);
      continue;
    }
    if (i + 1 == words->size()) return word + " needs a value";
    const std::string& value = (*words)[++i];
    char tail = 0;
    if (word == "--board") {
      int cols = 0, rows = 0;
      if (std::sscanf(value.c_str(), "%dx%d%c", &cols, &rows, &tail) != 2 || cols < 2 || rows < 2) {
        return "--board takes COLSxROWS inner corners, e.g. 9x6, not '" + value + "'";
      }
      board->inner_corners = {cols, rows};
    } else {
      double mm = 0.0;
      if (std::sscanf(value.c_str(), "%lf%c", &mm, &tail) != 1 || !(mm > 0.0)) {
        return "--square-mm takes a side > 0 in millimetres, not '" + value + "'";
      }
      board->square_m = mm / 1000.0;
    }
  }
  if (board->inner_corners.area() == 0) return "calibrate needs --board COLSxROWS";
  if (!(board->square_m > 0.0)) return "calibrate needs --square-mm MM";
  *words = rest;
  return "";
}

int Calibrate(std::vector<std::string> words) {
  Board board;
  if (const std::string error = TakeBoard(&words, &board); !error.empty()) return Usage(error);
  if (words.size() != 3) return Usage("calibrate takes LEFT_DIR RIGHT_DIR CALIB.yml");
  const auto pairs = pmf::tools::ImagePairs(words[0], words[1]);
  if (!pairs.ok()) return Fail(std::string(pairs.status().message()));
  std::vector<cv::Mat> lefts, rights;
  for (const auto& [left, right] : *pairs) {
    auto left_image = pmf::tools::ReadImage(left);
    auto right_image = pmf::tools::ReadImage(right);
    if (!left_image.ok()) return Fail(std::string(left_image.status().message()));
    if (!right_image.ok()) return Fail(std::string(right_image.status().message()));
    lefts.push_back(*left_image);
    rights.push_back(*right_image);
  }
  const auto rig = pmf::follow::CalibrateStereo(lefts, rights, board.inner_corners, board.square_m);
  if (!rig.ok()) return Fail(std::string(rig.status().message()));
  if (const auto saved = rig->Save(words[2]); !saved.ok()) {
    return Fail(std::string(saved.message()));
  }
  std::printf("%s: %zu pairs, RMS reprojection error %.3f px, baseline %.3f m\n", words[2].c_str(),
              pairs->size(), rig->rms_px, std::abs(rig->translation.at<double>(0)));
  return 0;
}

int Demo(const std::vector<std::string>& words) {
  if (words.size() != 1) return Usage("demo takes OUT_DIR");
#if PMF_RECORD_TURN_DEMO
  const auto summary = pmf::tools::WriteDemoTurn(words[0]);
  if (!summary.ok()) return Fail(std::string(summary.status().message()));
  const fs::path out = words[0];
  std::printf("%d turn frames in %s (and as a stereo pair in %s), %d scene frames in %s\n",
              summary->turn_frames, (out / "turn").c_str(), (out / "stereo").c_str(),
              summary->scene_frames, (out / "scene").c_str());
  return 0;
#else
  return Fail(
      "demo needs the test build (tests/target_id's synthetic turns): configure with "
      "PMF_BUILD_TESTS=ON");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return Usage("which command? calibrate, stereo or demo");
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage.data(), stdout);
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  for (const std::string& word : rest) {
    if (word == "--help" || word == "-h") {
      std::fputs(kUsage.data(), stdout);
      return 0;
    }
  }
  if (args[0] == "calibrate") return Calibrate(rest);
  for (const std::string& word : rest) {
    if (word.rfind("--", 0) == 0) return Usage("unknown option '" + word + "'");
  }
  if (args[0] == "stereo") return Stereo(rest);
  if (args[0] == "demo") return Demo(rest);
  return Usage("unknown command '" + args[0] + "'");
}
