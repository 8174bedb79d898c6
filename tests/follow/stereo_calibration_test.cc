// Stereo calibration on real data: the stereo calibration chessboards
// (calibrate, save, load, rectify, depth on the board), the calibration file
// format, and bad calibration input. What the images show is in
// labels/stereo.txt.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "pmf/follow/stereo_calibration.h"
#include "pmf/follow/stereo_depth.h"
#include "stereo_labels.h"

namespace pmf::follow {
namespace {

using testing::Labels;
using testing::LabelsDir;
using testing::ReadData;

// --- Chessboards: calibration, file round trip, depth on the board -----------

struct BoardPairs {
  std::vector<cv::Mat> left, right;
};

const BoardPairs& Boards() {
  static const BoardPairs boards = [] {
    BoardPairs b;
    for (const auto& [left, right] : Labels().pairs) {
      b.left.push_back(ReadData(left, cv::IMREAD_GRAYSCALE));
      b.right.push_back(ReadData(right, cv::IMREAD_GRAYSCALE));
    }
    return b;
  }();
  return boards;
}

// Calibrated once per test binary (0.5 s).
const core::StatusOr<StereoCalibration>& BoardCalibration() {
  static const core::StatusOr<StereoCalibration> calibration =
      CalibrateStereo(Boards().left, Boards().right, Labels().board, Labels().square_m);
  return calibration;
}

TEST(StereoCalibrationTest, ChessboardPairsGiveSubPixelCalibration) {
  ASSERT_EQ(Labels().pairs.size(), 13u);
  const auto& calibration = BoardCalibration();
  ASSERT_TRUE(calibration.ok()) << calibration.status();
  const cv::Mat& t = calibration->translation;
  std::printf(
      "chessboards: %zu pairs, RMS %.3f px, fx %.1f / %.1f px, T = (%.4f, %.4f, %.4f) m "
      "at %.3f m squares\n",
      Labels().pairs.size(), calibration->rms_px, calibration->camera_matrix_left.at<double>(0, 0),
      calibration->camera_matrix_right.at<double>(0, 0), t.at<double>(0), t.at<double>(1),
      t.at<double>(2), Labels().square_m);
  // Measured: RMS 0.215 px, T = (-0.0832, 0.0009, -0.0001) m, fx 533 / 537 px.
  EXPECT_GT(calibration->rms_px, 0.0);
  EXPECT_LT(calibration->rms_px, 1.0);
  // A left/right rig: the right camera 3.3 squares to the right, level.
  EXPECT_NEAR(t.at<double>(0), -3.34 * Labels().square_m, 0.1 * Labels().square_m);
  EXPECT_LT(std::abs(t.at<double>(1)), 0.1 * Labels().square_m);
  EXPECT_LT(std::abs(t.at<double>(2)), 0.1 * Labels().square_m);
}

TEST(StereoCalibrationTest, SaveLoadRoundTrip) {
  const auto& calibration = BoardCalibration();
  ASSERT_TRUE(calibration.ok()) << calibration.status();
  const auto path = std::filesystem::path(::testing::TempDir()) / "pmf_stereo_roundtrip.yaml";
  ASSERT_TRUE(calibration->Save(path).ok());
  const auto loaded = StereoCalibration::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  // FileStorage writes doubles with 16 significant digits.
  auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.total() == b.total() &&
           cv::norm(a.reshape(1, 1), b.reshape(1, 1), cv::NORM_INF) < 1e-12;
  };
  EXPECT_EQ(loaded->image_size, calibration->image_size);
  EXPECT_TRUE(same(loaded->camera_matrix_left, calibration->camera_matrix_left));
  EXPECT_TRUE(same(loaded->distortion_left, calibration->distortion_left));
  EXPECT_TRUE(same(loaded->camera_matrix_right, calibration->camera_matrix_right));
  EXPECT_TRUE(same(loaded->distortion_right, calibration->distortion_right));
  EXPECT_TRUE(same(loaded->rotation, calibration->rotation));
  EXPECT_TRUE(same(loaded->translation, calibration->translation));
  EXPECT_DOUBLE_EQ(loaded->rms_px, calibration->rms_px);
  std::filesystem::remove(path);
  EXPECT_EQ(calibration->Save("/nonexistent/pmf/stereo.yaml").code(),
            absl::StatusCode::kFailedPrecondition);
  StereoCalibration invalid = *calibration;
  invalid.rotation = cv::Mat::eye(2, 2, CV_64F);
  EXPECT_EQ(invalid.Save(path).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(path));
}

// The board's own pose (solvePnP in the rectified left image) predicts the
// depth at each inner corner; stereo must agree. Both scale with the assumed
// square size, so the check holds whatever the real size is.
TEST(StereoCalibrationTest, DepthOnTheBoardMatchesItsPose) {
  const auto& calibration = BoardCalibration();
  ASSERT_TRUE(calibration.ok()) << calibration.status();
  StereoDepthConfig config;
  // The boards are 0.28-0.40 m away (at 0.025 m squares): disparities of
  // ~115-165 px. Search 96-191 px and trust 0.2-1.0 m.
  config.min_disparity = 96;
  config.num_disparities = 96;
  config.min_depth_m = 0.2;
  config.max_depth_m = 1.0;
  const auto stereo = StereoDepth::Create(*calibration, config);
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  std::printf("rectified: f %.1f px, baseline %.4f m\n", (*stereo)->rectified_camera_matrix()(0, 0),
              (*stereo)->baseline_m());
  EXPECT_NEAR((*stereo)->baseline_m(), cv::norm(calibration->translation), 1e-9);

  const std::size_t kPair = 0;  // left01/right01: the board right of the blind band
  const auto rectified = (*stereo)->Rectify(Boards().left[kPair], Boards().right[kPair]);
  ASSERT_TRUE(rectified.ok()) << rectified.status();
  const auto depth = (*stereo)->Depth(Boards().left[kPair], Boards().right[kPair]);
  ASSERT_TRUE(depth.ok()) << depth.status();
  ASSERT_EQ(depth->size(), Boards().left[kPair].size());
  ASSERT_EQ(depth->type(), CV_32FC1);

  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCorners(rectified->left, Labels().board, corners));
  std::vector<cv::Point3f> board;
  for (int row = 0; row < Labels().board.height; ++row) {
    for (int col = 0; col < Labels().board.width; ++col) {
      board.emplace_back(col * Labels().square_m, row * Labels().square_m, 0.0f);
    }
  }
  cv::Mat rvec, tvec, rotation;
  ASSERT_TRUE(cv::solvePnP(board, corners, cv::Mat((*stereo)->rectified_camera_matrix()),
                           cv::noArray(), rvec, tvec));
  cv::Rodrigues(rvec, rotation);

  std::vector<double> relative_errors;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const cv::Mat p = rotation * cv::Mat(cv::Point3d(board[i])) + tvec;
    const double expected_m = p.at<double>(2);
    const float measured_m = depth->at<float>(cvRound(corners[i].y), cvRound(corners[i].x));
    if (measured_m > 0.0f)
      relative_errors.push_back(std::abs(measured_m - expected_m) / expected_m);
  }
  std::sort(relative_errors.begin(), relative_errors.end());
  const double median = relative_errors.empty() ? 1.0 : relative_errors[relative_errors.size() / 2];
  std::printf(
      "board depth: %zu of %zu corners have depth, board %.3f m away, median error %.2f%%, "
      "worst %.2f%%\n",
      relative_errors.size(), corners.size(), tvec.at<double>(2), 100 * median,
      relative_errors.empty() ? 100.0 : 100 * relative_errors.back());
  // Measured: 54 of 54 corners, board 0.398 m away, median error 0.11%,
  // worst 0.45%.
  EXPECT_GE(relative_errors.size(), corners.size() * 9 / 10);
  EXPECT_LT(median, 0.02);
}

// --- The calibration file format ----------------------------------------------

TEST(StereoCalibrationFileTest, HandWrittenRigLoads) {
  const auto calibration = StereoCalibration::Load(LabelsDir() / "synthetic_rig.yaml");
  ASSERT_TRUE(calibration.ok()) << calibration.status();
  EXPECT_EQ(calibration->image_size, cv::Size(512, 384));
  EXPECT_DOUBLE_EQ(calibration->camera_matrix_left.at<double>(0, 0), 400.0);
  EXPECT_DOUBLE_EQ(calibration->translation.at<double>(0), -0.12);
  EXPECT_EQ(calibration->rms_px, 0.0);  // optional key absent
}

TEST(StereoCalibrationFileTest, MissingFileIsNotFoundAndNamesIt) {
  const auto calibration = StereoCalibration::Load("/nonexistent/pmf/stereo.yaml");
  ASSERT_EQ(calibration.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(calibration.status().message().find("/nonexistent/pmf/stereo.yaml"), std::string::npos);
}

// Writes `text` to a temporary file and loads it.
core::Status LoadText(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(path) << text;
  const core::Status status = StereoCalibration::Load(path).status();
  std::filesystem::remove(path);
  return status;
}

std::string RigWithout(const std::string& key) {
  std::ifstream file(LabelsDir() / "synthetic_rig.yaml");
  std::string text, line;
  bool skipping = false;
  while (std::getline(file, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && line.rfind("   ", 0) == 0) continue;  // the matrix's body
    skipping = false;
    text += line + "\n";
  }
  return text;
}

TEST(StereoCalibrationFileTest, MissingKeyNamesFileAndKey) {
  const core::Status status = LoadText("pmf_no_rotation.yaml", RigWithout("rotation"));
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("pmf_no_rotation.yaml"), std::string::npos) << status;
  EXPECT_NE(status.message().find("'rotation'"), std::string::npos) << status;
}

TEST(StereoCalibrationFileTest, MalformedValuesAreInvalidArgument) {
  std::string text = RigWithout("translation");
  text += "translation: 0.12\n";  // a number, not a matrix
  EXPECT_EQ(LoadText("pmf_scalar_t.yaml", text).code(), absl::StatusCode::kInvalidArgument);
  text = RigWithout("rotation");
  text +=
      "rotation: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";  // not a rotation
  const core::Status status = LoadText("pmf_bad_r.yaml", text);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("rotation"), std::string::npos) << status;
  EXPECT_EQ(LoadText("pmf_not_yaml.yaml", "{{{ this is not [ yaml").code(),
            absl::StatusCode::kInvalidArgument);
}

// --- Bad input ----------------------------------------------------------------

TEST(StereoCalibrationTest, BadCalibrationInputIsInvalidArgument) {
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  const std::vector<cv::Mat> three(3, blank);
  const std::vector<cv::Mat> two(2, blank);
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  EXPECT_EQ(CalibrateStereo(three, two, {9, 6}, 0.025).status().code(), kInvalid);
  EXPECT_EQ(CalibrateStereo({}, {}, {9, 6}, 0.025).status().code(), kInvalid);
  EXPECT_EQ(CalibrateStereo(three, three, {9, 6}, 0.0).status().code(), kInvalid);
  EXPECT_EQ(CalibrateStereo(three, three, {1, 6}, 0.025).status().code(), kInvalid);
  // No board in blank images.
  const auto no_board = CalibrateStereo(three, three, {9, 6}, 0.025);
  EXPECT_EQ(no_board.status().code(), kInvalid);
  EXPECT_NE(no_board.status().message().find("0 of 3"), std::string::npos) << no_board.status();
  const std::vector<cv::Mat> mixed = {blank, cv::Mat(240, 320, CV_8UC1), blank};
  EXPECT_EQ(CalibrateStereo(mixed, mixed, {9, 6}, 0.025).status().code(), kInvalid);
}

}  // namespace
}  // namespace pmf::follow
