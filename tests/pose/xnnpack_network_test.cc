// The XNNPACK backend against the OpenCV dnn reference on a real photo: the
// same converted network must give the same heads, at the default input size
// and at another one (which also exercises the recompile on a size change).
//
// Tolerance: both run float32 with different summation orders (XNNPACK's
// packed GEMMs vs OpenCV's), so heads differ by rounding only. Measured on
// face-api's sample1.jpg: max abs diff <= 7e-6 on the sigmoid maps and
// <= 3.4e-4 cells on the regressions, offsets and box (256x192 and 320x256).
// The bounds leave 100x and 30x of room and still cannot move a keypoint
// visibly (1e-2 cells = 0.04 input px at stride 4).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/nn/flat_model.h"
#include "pmf/nn/xnnpack_graph.h"
#include "pmf/pose/letterbox.h"
#include "pmf/pose/movenet.h"
#include "pmf/pose/opencv_network.h"
#include "pmf/pose/xnnpack_network.h"

namespace pmf::pose {
namespace {

constexpr double kSigmoidTolerance = 1e-3;     // centre and keypoint heatmaps, [0, 1]
constexpr double kRegressionTolerance = 1e-2;  // offsets, regressions, box [cells]

std::string OnnxPath() { return (core::ModelsDir() / "movenet_multipose_lightning.onnx").string(); }
std::string FlatPath() { return (core::ModelsDir() / "movenet_multipose_lightning.xnn").string(); }

cv::Mat Letterboxed(cv::Size input_size) {
  const std::string path = (core::DataDir() / "face-api" / "sample1.jpg").string();
  const cv::Mat photo = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_FALSE(photo.empty()) << "missing test photo " << path << "; run scripts/setup";
  cv::Mat letterboxed;
  if (!photo.empty()) LetterboxImage(photo, input_size, &letterboxed);
  return letterboxed;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  if (a.size() != b.size()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

// The largest |a - b| over every element of every output of two graphs of
// one model.
double MaxAbsOutputDiff(const nn::XnnpackGraph& a, const nn::XnnpackGraph& b, std::size_t outputs) {
  double worst = 0.0;
  for (std::size_t k = 0; k < outputs; ++k) {
    const nn::FlatShape& shape = a.output_shape(k);
    const std::size_t count = std::size_t{shape.height} * shape.width * shape.channels;
    for (std::size_t i = 0; i < count; ++i) {
      worst = std::max<double>(worst, std::abs(a.output(k)[i] - b.output(k)[i]));
    }
  }
  return worst;
}

class XnnpackVersusOpenCvTest : public ::testing::TestWithParam<cv::Size> {
 protected:
  static void SetUpTestSuite() {
    auto opencv = OpenCvNetwork::Create(OnnxPath(), /*num_threads=*/0);
    ASSERT_TRUE(opencv.ok()) << opencv.status();
    auto xnnpack = XnnpackNetwork::Create(FlatPath(), {256, 192}, /*num_threads=*/2);
    ASSERT_TRUE(xnnpack.ok()) << xnnpack.status();
    opencv_ = opencv->release();
    xnnpack_ = xnnpack->release();
  }
  static void TearDownTestSuite() {
    delete opencv_;
    delete xnnpack_;
  }
  static OpenCvNetwork* opencv_;
  static XnnpackNetwork* xnnpack_;
};
OpenCvNetwork* XnnpackVersusOpenCvTest::opencv_ = nullptr;
XnnpackNetwork* XnnpackVersusOpenCvTest::xnnpack_ = nullptr;

TEST_P(XnnpackVersusOpenCvTest, HeadsOfARealPhotoAgree) {
  ASSERT_NE(opencv_, nullptr);
  ASSERT_NE(xnnpack_, nullptr);
  const cv::Size input_size = GetParam();
  const cv::Mat image = Letterboxed(input_size);
  ASSERT_FALSE(image.empty());

  const auto reference = opencv_->Run(image);
  ASSERT_TRUE(reference.ok()) << reference.status();
  const auto heads = xnnpack_->Run(image);
  ASSERT_TRUE(heads.ok()) << heads.status();

  EXPECT_EQ(heads->rows, input_size.height / 4);
  EXPECT_EQ(heads->cols, input_size.width / 4);
  EXPECT_EQ(heads->rows, reference->rows);
  EXPECT_EQ(heads->cols, reference->cols);
  EXPECT_EQ(heads->keypoint_heatmap.rows, 17);
  EXPECT_EQ(heads->keypoint_regress.rows, 34);
  EXPECT_LE(MaxAbsDiff(heads->centre, reference->centre), kSigmoidTolerance);
  EXPECT_LE(MaxAbsDiff(heads->keypoint_heatmap, reference->keypoint_heatmap), kSigmoidTolerance);
  EXPECT_LE(MaxAbsDiff(heads->keypoint_regress, reference->keypoint_regress), kRegressionTolerance);
  EXPECT_LE(MaxAbsDiff(heads->keypoint_offset, reference->keypoint_offset), kRegressionTolerance);
  EXPECT_LE(MaxAbsDiff(heads->box_scale, reference->box_scale), kRegressionTolerance);
  EXPECT_LE(MaxAbsDiff(heads->box_offset, reference->box_offset), kRegressionTolerance);
  // The photo's three people are in the heads, not an all-zero map that would
  // agree trivially.
  double peak = 0;
  cv::minMaxLoc(heads->centre, nullptr, &peak);
  EXPECT_GT(peak, 0.5);
}

// 256x192 is the default; 320x256 is another 4:3-ish size; back to 256x192
// checks that recompiling for a size and back leaves nothing stale.
INSTANTIATE_TEST_SUITE_P(InputSizes, XnnpackVersusOpenCvTest,
                         ::testing::Values(cv::Size(256, 192), cv::Size(320, 256),
                                           cv::Size(256, 192)),
                         [](const ::testing::TestParamInfo<cv::Size>& info) {
                           return std::to_string(info.param.width) + "x" +
                                  std::to_string(info.param.height) + "_" +
                                  std::to_string(info.index);
                         });

TEST(MoveNetBackendTest, BothBackendsFindTheSamePeople) {
  const cv::Mat photo =
      cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty()) << "missing test photo; run scripts/setup";
  std::vector<std::vector<core::Person>> found;
  for (const auto backend :
       {MoveNetConfig::Backend::kXnnpack, MoveNetConfig::Backend::kOpenCvDnn}) {
    MoveNetConfig config;
    config.backend = backend;
    config.precision = MoveNetConfig::Precision::kFp32;  // the same arithmetic as OpenCV dnn
    auto detector = MoveNetDetector::Create(config);
    ASSERT_TRUE(detector.ok()) << BackendName(backend) << ": " << detector.status();
    auto people = (*detector)->Detect(photo);
    ASSERT_TRUE(people.ok()) << people.status();
    found.push_back(*std::move(people));
  }
  ASSERT_EQ(found[0].size(), 3u);  // labels/photos.txt: three people
  ASSERT_EQ(found[0].size(), found[1].size());
  for (std::size_t p = 0; p < found[0].size(); ++p) {
    for (std::size_t k = 0; k < core::kNumKeypoints; ++k) {
      // 0.5 px of a 1920 px photo: the keypoints are the same up to rounding.
      EXPECT_NEAR(found[0][p].keypoints[k].x, found[1][p].keypoints[k].x, 0.5) << p << "/" << k;
      EXPECT_NEAR(found[0][p].keypoints[k].y, found[1][p].keypoints[k].y, 0.5) << p << "/" << k;
    }
  }
}

// The int8 network as the detector builds it, against float32 (the default) on
// the same photo. Its keypoint tolerance is docs/pose-precision.md's, tested
// on the labelled photos (tests/pipeline/pose_precision_photos_test.cc);
// here the heads: measured on sample1.jpg at 256x192, max abs diff 0.030 on
// the centre map, 0.025 on the keypoint heatmaps, 0.32 cells on the keypoint
// offsets; the bounds leave about 3x of room.
TEST(MoveNetPrecisionTest, Int8HeadsStayNearFloat32) {
  MoveNetConfig config;
  ASSERT_EQ(config.precision, MoveNetConfig::Precision::kFp32);
  config.precision = MoveNetConfig::Precision::kInt8;
  auto int8 = CreateXnnpackNetwork(config);
  ASSERT_TRUE(int8.ok()) << int8.status();
  EXPECT_EQ((*int8)->graph().int8_layers(), 14u);  // MoveNet's 6x8 encoder stage
  config.precision = MoveNetConfig::Precision::kFp32;
  auto fp32 = CreateXnnpackNetwork(config);
  ASSERT_TRUE(fp32.ok()) << fp32.status();
  EXPECT_EQ((*fp32)->graph().int8_layers(), 0u);
  const cv::Mat input = Letterboxed({256, 192});
  auto a = (*fp32)->Run(input);
  ASSERT_TRUE(a.ok()) << a.status();
  const HeadTensors fp32_heads = *a;  // views of the network's buffers
  auto b = (*int8)->Run(input);
  ASSERT_TRUE(b.ok()) << b.status();
  std::printf("int8 vs fp32 max abs diff: centre %.4f, keypoint heatmap %.4f, offsets %.4f\n",
              MaxAbsDiff(fp32_heads.centre, b->centre),
              MaxAbsDiff(fp32_heads.keypoint_heatmap, b->keypoint_heatmap),
              MaxAbsDiff(fp32_heads.keypoint_offset, b->keypoint_offset));
  EXPECT_LT(MaxAbsDiff(fp32_heads.centre, b->centre), 0.1);
  EXPECT_LT(MaxAbsDiff(fp32_heads.keypoint_heatmap, b->keypoint_heatmap), 0.1);
  EXPECT_LT(MaxAbsDiff(fp32_heads.keypoint_offset, b->keypoint_offset), 1.0);
  EXPECT_GT(MaxAbsDiff(fp32_heads.keypoint_heatmap, b->keypoint_heatmap), 0.0) << "int8 ran";
}

// The pose network splits its wide 6x8 blocks into pieces whose weights fit
// the L2 (XnnpackGraphOptions::split_weights_above_bytes); the same sums in
// another order, so every head stays within 1e-4 of the whole graph's.
TEST(MoveNetSplitBlocksTest, HeadsOfARealPhotoMatchTheUnsplitGraph) {
  auto model = nn::LoadFlatModel(FlatPath());
  ASSERT_TRUE(model.ok()) << model.status();
  const auto shared = std::make_shared<const nn::FlatModel>(std::move(*model));
  nn::XnnpackGraphOptions split;
  split.split_weights_above_bytes = 512 * 1024;  // as XnnpackNetwork compiles it
  auto whole = nn::XnnpackGraph::Create(shared, 192, 256, /*threadpool=*/nullptr);
  auto pieces = nn::XnnpackGraph::Create(shared, 192, 256, /*threadpool=*/nullptr, split);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_TRUE(pieces.ok()) << pieces.status();
  const cv::Mat input = Letterboxed({256, 192});
  ASSERT_FALSE(input.empty());
  for (auto* graph : {whole->get(), pieces->get()}) {
    FillNetworkInput(input, graph->input());
    ASSERT_TRUE(graph->InvokeOnCaller().ok());
  }
  const double worst = MaxAbsOutputDiff(**whole, **pieces, shared->outputs.size());
  std::printf("split blocks vs whole graph, all heads: max abs diff %.2g\n", worst);
  EXPECT_LE(worst, 1e-4);
}

// pmf's kernels (the default for float32 where the CPU has AVX-512) against
// XNNPACK's runtime on the same photo: the 1x1 layers sum in XNNPACK's order,
// the depthwise ones their 9 taps in another, so rounding only: 1.1e-4
// measured (on the regression heads, whose values are in the tens), where
// onnxruntime and XNNPACK differ by 8.8e-5 on the same input (pmf-bench
// --peers); on the pool and on the caller (their tasks split the pixels and
// channels differently).
TEST(MoveNetPointwiseKernelsTest, HeadsOfARealPhotoMatchXnnpacksRuntime) {
  auto model = nn::LoadFlatModel(FlatPath());
  ASSERT_TRUE(model.ok()) << model.status();
  if (!nn::XnnpackGraph::PointwiseKernelsRun(*model)) GTEST_SKIP() << "this CPU lacks AVX-512F";
  const auto shared = std::make_shared<const nn::FlatModel>(std::move(*model));
  auto pool = nn::MakeXnnpackThreadpool(2);
  ASSERT_TRUE(pool.ok()) << pool.status();
  nn::XnnpackGraphOptions pointwise;
  pointwise.pointwise_kernels = true;
  auto xnnpack = nn::XnnpackGraph::Create(shared, 192, 256, *pool);
  auto ours = nn::XnnpackGraph::Create(shared, 192, 256, *pool, pointwise);
  ASSERT_TRUE(xnnpack.ok()) << xnnpack.status();
  ASSERT_TRUE(ours.ok()) << ours.status();
  EXPECT_EQ((*ours)->pointwise_layers(), 53u) << "every 1x1 convolution of MoveNet";
  EXPECT_EQ((*ours)->depthwise_layers(), 26u) << "every depthwise convolution of MoveNet";
  const cv::Mat input = Letterboxed({256, 192});
  ASSERT_FALSE(input.empty());
  FillNetworkInput(input, (*xnnpack)->input());
  ASSERT_TRUE((*xnnpack)->InvokeOnCaller().ok());
  FillNetworkInput(input, (*ours)->input());
  for (const bool on_pool : {true, false}) {
    // Invoke() may pick either; InvokeOnCaller() is the caller for sure.
    ASSERT_TRUE((on_pool ? (*ours)->Invoke() : (*ours)->InvokeOnCaller()).ok());
    const double worst = MaxAbsOutputDiff(**xnnpack, **ours, shared->outputs.size());
    std::printf("pmf's kernels (%s) vs XNNPACK's runtime, all heads: max abs diff %.2g\n",
                on_pool ? "Invoke" : "caller", worst);
    EXPECT_LE(worst, 3e-4);
  }
}

TEST(MoveNetPrecisionTest, Int8WithoutValueRangesNamesSetup) {
  MoveNetConfig config;
  config.precision = MoveNetConfig::Precision::kInt8;  // fp32, the default, reads no ranges
  config.value_ranges_path = (core::ModelsDir() / "no-such.ranges").string();
  const auto network = CreateXnnpackNetwork(config);
  EXPECT_EQ(network.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(network.status().message().find("scripts/setup"), std::string::npos);
}

}  // namespace
}  // namespace pmf::pose
