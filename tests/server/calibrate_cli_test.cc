// `pmf calibrate` (the real CLI) against the real pmf-server binary and its
// models, on real photos made into the bad calibrations a new user makes:
// several people in view, a person off the image centre, distances in the
// wrong order, a mistyped distance. Then the server loads the profile and
// says so in its start-up log.
//
// Real keypoints at known distance ratios: the left man of OpenCV's
// basketball1.png (standing, whole body in view) shrunk by 1/k into a grey
// 640x480 frame is the same man k times as far from the same camera
// (tests/pipeline/pipeline_test.cc measures the estimate scaling with k). His
// true distance is unknown; 2.6 m is what the default profile gives him, so
// his frames are "at" 2.6 m x k.
#include <fcntl.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "pmf/geometry/calibration_profile.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

constexpr double kBaseDistanceM = 2.6;  // [m] the man at k = 1

// Starts `binary` with `args`, its stderr (the server's log) into `log_file`.
pid_t SpawnLoggingTo(const std::string& binary, std::vector<std::string> args,
                     const std::filesystem::path& log_file) {
  std::vector<char*> argv;
  std::string path = binary;
  argv.push_back(path.data());
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || ::dup2(fd, STDERR_FILENO) < 0) _exit(127);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class CalibrateCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDataDir();
    std::filesystem::create_directories(dir_);
    basketball_ = cv::imread((core::DataDir() / "opencv" / "basketball1.png").string());
    ASSERT_FALSE(basketball_.empty()) << "run scripts/setup";
    port_ = StartServer("first", {});
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    for (pid_t pid : pids_) {
      kill(pid, SIGTERM);
      WaitForExit(pid, 15s);
    }
    std::filesystem::remove_all(dir_);
  }

  // A pmf-server on a free port with `extra` arguments, logging to
  // DIR/NAME.log; its port, 0 if it did not start.
  int StartServer(const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {"--listen", "127.0.0.1:0", "--data-dir",
                                     (dir_ / (name + "-data")).string(),
                                     "--port-file=" + (dir_ / (name + ".port")).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    pids_.push_back(SpawnLoggingTo(PMF_SERVER_BINARY, args, dir_ / (name + ".log")));
    return ReadPort(dir_ / (name + ".port"), 60s).value_or(0);
  }

  // basketball1's left man shrunk by 1/k into a grey 640x480 frame, his
  // crop's centre `offset_px` right of the frame's centre (negative: left);
  // written as DIR/NAME.png.
  std::string ManFrame(const std::string& name, double k, int offset_px = 0) {
    cv::Mat frame(basketball_.size(), basketball_.type(), cv::Scalar::all(110));
    cv::Mat small;
    cv::resize(basketball_(cv::Rect(0, 0, 300, basketball_.rows)), small, {}, 1.0 / k, 1.0 / k,
               cv::INTER_AREA);
    const int x = (frame.cols - small.cols) / 2 + offset_px;
    small.copyTo(frame(cv::Rect(x, (frame.rows - small.rows) / 2, small.cols, small.rows)));
    const std::string path = (dir_ / (name + ".png")).string();
    EXPECT_TRUE(cv::imwrite(path, frame));
    return path;
  }

  // "IMAGE=D" for the man shrunk by 1/k, claimed to be at `distance_m`.
  std::string ManAt(double k, double distance_m, int offset_px = 0) {
    const std::string name = "man" + std::to_string(static_cast<int>(k * 10)) +
                             (offset_px != 0 ? "-off" : "");
    return ManFrame(name, k, offset_px) + "=" + std::to_string(distance_m);
  }

  CliRun Calibrate(std::vector<std::string> args) {
    args.insert(args.begin(), {"calibrate", "--out", Profile().string(),
                               "--server=127.0.0.1:" + std::to_string(port_), "--timeout=120"});
    return Pmf(args);
  }
  std::filesystem::path Profile() const { return dir_ / "man.txt"; }

  std::filesystem::path dir_;
  cv::Mat basketball_;
  int port_ = 0;
  std::vector<pid_t> pids_;
};

TEST_F(CalibrateCliTest, GoodPhotosGiveAProfileThatPlacesEachBackAndTheServerLogsIt) {
  const CliRun run = Calibrate({ManAt(1.0, kBaseDistanceM), ManAt(1.5, 1.5 * kBaseDistanceM),
                                ManAt(2.0, 2.0 * kBaseDistanceM)});
  std::printf("%s", run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("re-estimated with the new profile (limit 10 %):"));
  // Turned toward the person (EstimatePosition) the limbs differ a little from
  // the raw image's the profile holds.
  EXPECT_THAT(run.output, ::testing::ContainsRegex(
                              "man15.png: given 3.90 m, estimated 3.[89][0-9] m, error [+-]0.0[0-9] m "
                              "\\([+-][0-9].[0-9] %\\) by [a-z_]+"));
  ASSERT_TRUE(geometry::LoadProfile(Profile().string()).ok());

  // The first server has no profile; one started with it names it.
  const std::string first_log = ReadFile(dir_ / "first.log");
  EXPECT_THAT(first_log, HasSubstr("calibration profiles: none loaded"));
  EXPECT_THAT(first_log,
              HasSubstr("default calibration profile: none, the average adult (docs/calibration.md)"));
  EXPECT_THAT(first_log, HasSubstr("horizontal field of view: 57.2 deg (when a request gives none)"));
  std::ofstream(dir_ / "config.json")
      << R"({"camera": {"calibration_profiles": {"man": "man.txt"}, "default_profile": "man"}})";
  ASSERT_GT(StartServer("second", {"--config", (dir_ / "config.json").string()}), 0);
  const std::string second_log = ReadFile(dir_ / "second.log");
  std::printf("%s", second_log.c_str());
  EXPECT_THAT(second_log, HasSubstr("calibration profile \"man\": " + Profile().string() +
                                    ", made for 640 px wide images at 57.2 deg"));
  EXPECT_THAT(second_log, HasSubstr("default calibration profile: \"man\""));
}

// face-api's sample1.jpg: three women at a bar.
TEST_F(CalibrateCliTest, SeveralPeopleInViewAreRefusedUnlessTheUserPicksOne) {
  const std::string group = (core::DataDir() / "face-api" / "sample1.jpg").string() + "=2";
  const CliRun refused = Calibrate({group});
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_THAT(refused.output,
              HasSubstr("sample1.jpg: 3 people in view; calibration measures one person"));
  EXPECT_THAT(refused.output, HasSubstr("--pick largest or --pick centre"));
  EXPECT_FALSE(std::filesystem::exists(Profile()));

  const CliRun picked = Calibrate({"--pick", "centre", group});
  std::printf("%s", picked.output.c_str());
  EXPECT_EQ(picked.exit_code, 0) << picked.output;
  EXPECT_THAT(picked.output, HasSubstr("3 people, measured #"));
}

// The man's crop 200 px left of the centre: about 18 deg off the axis.
TEST_F(CalibrateCliTest, APersonFarOffTheImageCentreIsRefusedSayingByHowMuch) {
  const std::vector<std::string> images = {ManAt(1.0, kBaseDistanceM, -170),
                                           ManAt(1.5, 1.5 * kBaseDistanceM, -170)};
  const CliRun refused = Calibrate(images);
  std::printf("%s", refused.output.c_str());
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_THAT(refused.output, ::testing::ContainsRegex(
                                  "man10-off.png: the person is [0-9]+ px \\([0-9]+ % of the width\\) "
                                  "off the image centre, [0-9.]+ deg off the optical axis: the limbs "
                                  "read [0-9.]+ % long"));
  EXPECT_THAT(refused.output, HasSubstr("(limit 3 %); stand in the middle of the image, or pass --force"));
  EXPECT_FALSE(std::filesystem::exists(Profile()));

  std::vector<std::string> forced = images;
  forced.push_back("--force");
  const CliRun written = Calibrate(forced);
  EXPECT_EQ(written.exit_code, 0) << written.output;
  EXPECT_THAT(written.output, HasSubstr("(limit 3 %); used anyway (--force)"));
}

// The nearest and the middle frames' distances swapped: every limb grows
// from 2.6 to 3.9 m.
TEST_F(CalibrateCliTest, DistancesInTheWrongOrderAreRefused) {
  const CliRun run = Calibrate({ManAt(1.0, 1.5 * kBaseDistanceM), ManAt(1.5, kBaseDistanceM),
                                ManAt(2.0, 2.0 * kBaseDistanceM)});
  std::printf("%s", run.output.c_str());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, ::testing::ContainsRegex(
                              "[0-9]+ of the [0-9]+ limbs measured at 2.6 m \\(.*man15.png\\) and "
                              "3.9 m \\(.*man10.png\\) are longer at 3.9 m, but a limb shrinks with "
                              "distance: are those distances swapped or mistyped\\?"));
  EXPECT_FALSE(std::filesystem::exists(Profile()));
}

// The middle frame typed as 2.6 m like the nearest: the two are averaged, and
// the profile places neither where it was said to be.
TEST_F(CalibrateCliTest, AProfileThatMisplacesItsOwnImagesIsNotWritten) {
  const CliRun run = Calibrate({ManAt(1.0, kBaseDistanceM), ManAt(1.5, kBaseDistanceM),
                                ManAt(2.0, 2.0 * kBaseDistanceM)});
  std::printf("%s", run.output.c_str());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, ::testing::ContainsRegex(
                              "man10.png: given 2.60 m, estimated [0-9.]+ m, error -0.[0-9]+ m "
                              "\\(-[0-9.]+ %\\)"));
  EXPECT_THAT(run.output, ::testing::ContainsRegex(
                              "man15.png: given 2.60 m, estimated [0-9.]+ m, error \\+0.[0-9]+ m "
                              "\\(\\+[0-9.]+ %\\)"));
  EXPECT_THAT(run.output, HasSubstr("not writing " + Profile().string() + ": 2 of 3 images "
                                    "re-estimate more than 10 % off"));
  EXPECT_FALSE(std::filesystem::exists(Profile()));
}

}  // namespace
}  // namespace pmf::server::testing
