// pmf-record-turn OUT_DIR: writes, as a wheelchair's recorder would and in the
// layout `pmf target create` and examples/python/follow_target.py read
// (colour frames, each with <stem>.depth.png: 16-bit millimetres):
//   OUT_DIR/turn/frameNNN.{png,depth.png}  a 360-degree turn at 1 m of the
//       floral shirt of opencv's basketball1.png (synthetic_turn.h: the real
//       crop of tests/identify/labels/appearances.txt "hawaiian" on a box)
//   OUT_DIR/scene/basketball1.{png,depth.png}  the real photo: that man on
//       the right, another man on the left; every pixel 2 m deep
//   OUT_DIR/scene/messi5.{png,depth.png}  the real photo of another man
//       (the target gone); every pixel 3 m deep
// For the Python examples' test (examples/python/test_examples.py).
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "synthetic_turn.h"

namespace {

namespace synthetic = pmf::identify::synthetic;

constexpr int kTurnFrames = 36;  // every 10 degrees
constexpr std::uint64_t kSeed = 3;

cv::Mat Millimetres(const cv::Mat& depth_m) {
  cv::Mat mm;
  depth_m.convertTo(mm, CV_16U, 1000.0);
  return mm;
}

bool WriteFrame(const std::filesystem::path& stem, const cv::Mat& bgr, const cv::Mat& depth_mm) {
  return cv::imwrite(stem.string() + ".png", bgr) &&
         cv::imwrite(stem.string() + ".depth.png", depth_mm);
}

// A real photo from the data dir with every pixel `depth_mm` deep.
bool WriteScene(const std::filesystem::path& dir, const std::string& file, std::uint16_t depth_mm) {
  const cv::Mat bgr = cv::imread((pmf::core::DataDir() / "opencv" / file).string());
  if (bgr.empty()) return false;
  const cv::Mat depth(bgr.size(), CV_16U, cv::Scalar(depth_mm));
  return WriteFrame(dir / std::filesystem::path(file).stem(), bgr, depth);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: pmf-record-turn OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out / "turn");
  std::filesystem::create_directories(out / "scene");
  auto appearances = synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, pmf::core::DataDir());
  if (!appearances.ok()) {
    std::fprintf(stderr, "pmf-record-turn: %s\n",
                 std::string(appearances.status().message()).c_str());
    return 1;
  }
  const synthetic::Appearance* floral = nullptr;
  for (const auto& appearance : *appearances) {
    if (appearance.name == "hawaiian") floral = &appearance;
  }
  const auto wall =
      synthetic::LoadBackground(pmf::core::DataDir() / "face-api" / "sample2.jpg", {640, 480});
  if (floral == nullptr || !wall.ok()) {
    std::fprintf(stderr,
                 "pmf-record-turn: no \"hawaiian\" appearance or wall photo; run scripts/setup\n");
    return 1;
  }
  const auto turn = synthetic::MakeTurn(*floral, *wall, kTurnFrames, kSeed);
  for (std::size_t i = 0; i < turn.size(); ++i) {
    const auto stem = out / "turn" / ("frame" + std::to_string(100 + i));
    if (!WriteFrame(stem, turn[i].bgr, Millimetres(turn[i].depth_m))) {
      std::fprintf(stderr, "pmf-record-turn: cannot write %s.png\n", stem.string().c_str());
      return 1;
    }
  }
  if (!WriteScene(out / "scene", "basketball1.png", 2000) ||
      !WriteScene(out / "scene", "messi5.jpg", 3000)) {
    std::fprintf(stderr,
                 "pmf-record-turn: cannot read or write the scene photos; run scripts/setup\n");
    return 1;
  }
  std::printf("%zu turn frames in %s, 2 scene frames in %s\n", turn.size(),
              (out / "turn").string().c_str(), (out / "scene").string().c_str());
  return 0;
}
