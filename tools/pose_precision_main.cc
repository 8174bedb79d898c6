// pmf-pose-precision: the pose network's int8 precision (docs/pose-precision.md).
//
//   pmf-pose-precision --calibrate [--photos FILE] [--out FILE]
//       Runs the float32 network on the calibration photos
//       (tools/labels/pose_calibration.txt, each also mirrored) and writes
//       the range of every value, which MoveNetConfig::precision = int8
//       quantizes with; default out: <models>/movenet_multipose_lightning.ranges.
//   pmf-pose-precision --time [--runs N] [--threads N]
//       The network alone on a real photo, float32 and int8 interleaved in
//       one run: median [ms] of each and their ratio.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "pmf/nn/flat_model.h"
#include "pmf/nn/value_ranges.h"
#include "pmf/nn/xnnpack_graph.h"
#include "pmf/pose/letterbox.h"
#include "pmf/pose/xnnpack_network.h"

namespace {

// MoveNetConfig's default input.
const cv::Size kInputSize(256, 192);

std::string FlatPath() {
  return (pmf::core::ModelsDir() / "movenet_multipose_lightning.xnn").string();
}

// One "<file> [rotate 90|270] [frame N]" line of the photo list.
pmf::core::StatusOr<cv::Mat> ReadPhoto(const std::string& line) {
  std::istringstream in(line);
  std::string file, word;
  int rotate = 0, frame = -1;
  in >> file;
  while (in >> word) {
    if (word == "rotate") in >> rotate;
    if (word == "frame") in >> frame;
  }
  const std::string path = (pmf::core::DataDir() / file).string();
  cv::Mat image;
  if (frame >= 0) {
    cv::VideoCapture video(path);
    for (int i = 0; i <= frame && video.read(image); ++i) {
    }
  } else {
    image = cv::imread(path, cv::IMREAD_COLOR);
  }
  if (image.empty()) return absl::NotFoundError("cannot read " + line + " (run scripts/setup)");
  if (rotate == 90) cv::rotate(image, image, cv::ROTATE_90_CLOCKWISE);
  if (rotate == 270) cv::rotate(image, image, cv::ROTATE_90_COUNTERCLOCKWISE);
  return image;
}

pmf::core::StatusOr<std::vector<cv::Mat>> ReadPhotos(const std::string& list) {
  std::ifstream file(list);
  if (!file) return absl::NotFoundError("cannot read " + list);
  std::vector<cv::Mat> photos;
  for (std::string line; std::getline(file, line);) {
    if (line.empty() || line[0] == '#') continue;
    PMF_ASSIGN_OR_RETURN(cv::Mat photo, ReadPhoto(line));
    photos.push_back(photo);
  }
  return photos;
}

pmf::core::StatusOr<std::shared_ptr<const pmf::nn::FlatModel>> LoadModel() {
  PMF_ASSIGN_OR_RETURN(pmf::nn::FlatModel model, pmf::nn::LoadFlatModel(FlatPath()));
  return std::make_shared<const pmf::nn::FlatModel>(std::move(model));
}

void Letterboxed(const cv::Mat& photo, pmf::nn::XnnpackGraph& graph) {
  cv::Mat letterboxed;
  pmf::pose::LetterboxImage(photo, kInputSize, &letterboxed);
  pmf::pose::FillNetworkInput(letterboxed, graph.input());
}

int Calibrate(const std::string& photo_list, std::string out) {
  if (out.empty()) out = pmf::pose::ValueRangesPathNextTo(FlatPath());
  auto photos = ReadPhotos(photo_list);
  auto model = LoadModel();
  if (!photos.ok() || !model.ok()) {
    std::fprintf(stderr, "pmf-pose-precision: %s\n",
                 std::string((photos.ok() ? model.status() : photos.status()).message()).c_str());
    return 1;
  }
  pmf::nn::XnnpackGraphOptions options;
  options.expose_all_values = true;
  auto graph = pmf::nn::XnnpackGraph::Create(*model, kInputSize.height, kInputSize.width,
                                             /*threadpool=*/nullptr, options);
  if (!graph.ok()) {
    std::fprintf(stderr, "pmf-pose-precision: %s\n", std::string(graph.status().message()).c_str());
    return 1;
  }
  pmf::nn::ValueRanges ranges;
  for (const cv::Mat& photo : *photos) {
    for (const bool mirrored : {false, true}) {
      cv::Mat image = photo;
      if (mirrored) cv::flip(photo, image, /*flipCode=*/1);
      Letterboxed(image, **graph);
      if (const auto status = (*graph)->InvokeOnCaller(); !status.ok()) {
        std::fprintf(stderr, "pmf-pose-precision: %s\n", std::string(status.message()).c_str());
        return 1;
      }
      pmf::nn::WidenRanges((*graph)->values(), ranges);
    }
  }
  if (const auto status = pmf::nn::SaveValueRanges(ranges, out); !status.ok()) {
    std::fprintf(stderr, "pmf-pose-precision: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  std::printf(
      "pmf-pose-precision: %zu value ranges from %zu photos (and their mirror images) -> %s\n",
      ranges.ranges.size(), photos->size(), out.c_str());
  return 0;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

double TimeOnce(pmf::nn::XnnpackGraph& graph, int threads) {
  const auto start = std::chrono::steady_clock::now();
  const auto status = threads == 1 ? graph.InvokeOnCaller() : graph.Invoke();
  if (!status.ok())
    std::fprintf(stderr, "pmf-pose-precision: %s\n", std::string(status.message()).c_str());
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

int Time(int runs, int threads) {
  auto model = LoadModel();
  auto ranges =
      model.ok() ? pmf::nn::LoadValueRanges(pmf::pose::ValueRangesPathNextTo(FlatPath()), **model)
                 : pmf::core::StatusOr<pmf::nn::ValueRanges>(model.status());
  auto photo = ReadPhoto("face-api/sample1.jpg");
  auto pool = pmf::nn::MakeXnnpackThreadpool(threads);
  if (!ranges.ok() || !photo.ok() || !pool.ok()) {
    std::fprintf(stderr, "pmf-pose-precision: cannot time: %s\n",
                 std::string((!ranges.ok() ? ranges.status() : photo.status()).message()).c_str());
    return 1;
  }
  pmf::nn::XnnpackGraphOptions int8_options;
  int8_options.int8_ranges = &*ranges;
  auto fp32 = pmf::nn::XnnpackGraph::Create(*model, kInputSize.height, kInputSize.width, *pool);
  auto int8 = pmf::nn::XnnpackGraph::Create(*model, kInputSize.height, kInputSize.width, *pool,
                                            int8_options);
  if (!fp32.ok() || !int8.ok()) {
    std::fprintf(stderr, "pmf-pose-precision: %s\n",
                 std::string((fp32.ok() ? int8.status() : fp32.status()).message()).c_str());
    return 1;
  }
  Letterboxed(*photo, **fp32);
  Letterboxed(*photo, **int8);
  std::vector<double> fp32_ms, int8_ms;
  for (int i = 0; i < runs + 10; ++i) {  // 10 warm-up runs each
    const double a = TimeOnce(**fp32, threads);
    const double b = TimeOnce(**int8, threads);
    if (i >= 10) fp32_ms.push_back(a), int8_ms.push_back(b);
  }
  std::vector<double> ratios;
  for (std::size_t i = 0; i < fp32_ms.size(); ++i) ratios.push_back(int8_ms[i] / fp32_ms[i]);
  const double fp32_min = *std::min_element(fp32_ms.begin(), fp32_ms.end());
  const double int8_min = *std::min_element(int8_ms.begin(), int8_ms.end());
  std::printf(
      "network alone, %dx%d, %d thread(s), %d runs interleaved: fp32 median %.2f ms (min "
      "%.2f), int8 median %.2f ms (min %.2f; %zu of %zu layers int8); int8/fp32 medians "
      "%.3f, mins %.3f, median of pairs %.3f\n",
      kInputSize.width, kInputSize.height, threads, runs, Median(fp32_ms), fp32_min,
      Median(int8_ms), int8_min, (*int8)->int8_layers(), (*model)->layers.size(),
      Median(int8_ms) / Median(fp32_ms), int8_min / fp32_min, Median(ratios));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode, photos = PMF_POSE_CALIBRATION_PHOTOS, out;
  int runs = 100, threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--calibrate" || arg == "--time") {
      mode = arg;
    } else if (arg == "--photos" && has_value) {
      photos = argv[++i];
    } else if (arg == "--out" && has_value) {
      out = argv[++i];
    } else if (arg == "--runs" && has_value) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--threads" && has_value) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else {
      mode.clear();
      break;
    }
  }
  if (mode == "--calibrate") return Calibrate(photos, out);
  if (mode == "--time") return Time(runs, threads);
  std::fprintf(stderr,
               "usage: pmf-pose-precision --calibrate [--photos FILE] [--out FILE]\n"
               "       pmf-pose-precision --time [--runs N] [--threads N]\n");
  return 2;
}
