// `pmf calibrate` (client/calibrate_command.h) with a fake Analyze that
// returns projected skeletons; the gRPC call itself is main.cc's.
#include "calibrate_command.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pmf/geometry/position.h"
#include "projected_skeleton.h"

namespace pmf::client {
namespace {

using geometry::testing::FacingCameraAt;
using geometry::testing::PepperCamera;
using geometry::testing::Project;
using ::testing::HasSubstr;

// "at2.5.jpg" shows the average adult 2.5 m away, plus a small bystander;
// "alone_at2.5.jpg" the adult alone; "longthigh_at3.jpg" the adult with the
// left knee misplaced 60 % too far from the hip, as a detector may put it.
core::StatusOr<AnalyzedImage> FakeAnalyze(const std::string& path) {
  if (path == "missing.jpg") return absl::NotFoundError("cannot read missing.jpg");
  if (path == "empty.jpg") return AnalyzedImage{640, 480, {}};
  const double distance = std::stod(path.substr(path.find("at") + 2));
  AnalyzedImage image{path.find("wide") != std::string::npos ? 1280 : 640, 480, {}};
  if (path.find("alone") == std::string::npos) {
    image.people.push_back(Project(PepperCamera(), FacingCameraAt(distance + 4.0, 0.3)));
  }
  core::Person adult = Project(PepperCamera(), FacingCameraAt(distance, 0.0));
  if (path.find("longthigh") != std::string::npos) {
    const core::Keypoint& hip = adult.at(core::KeypointId::kLeftHip);
    core::Keypoint& knee = adult.at(core::KeypointId::kLeftKnee);
    knee.x = hip.x + 1.6f * (knee.x - hip.x);
    knee.y = hip.y + 1.6f * (knee.y - hip.y);
  }
  image.people.push_back(adult);
  return image;
}

std::vector<std::string> Args(std::initializer_list<const char*> args) {
  return std::vector<std::string>(args.begin(), args.end());
}

TEST(CalibrateCommandTest, ParsesImagesDistancesAndOptions) {
  const auto options = ParseCalibrateArgs(
      Args({"--out", "p.txt", "--hfov=60", "--server", "robot:50051", "a=b.jpg=2.5", "c.jpg=3m"}));
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_EQ(options->out_path, "p.txt");
  EXPECT_EQ(options->server, "robot:50051");
  EXPECT_DOUBLE_EQ(options->horizontal_fov_deg, 60.0);
  ASSERT_EQ(options->images.size(), 2u);
  EXPECT_EQ(options->images[0].path, "a=b.jpg");  // the last '=' splits
  EXPECT_DOUBLE_EQ(options->images[0].distance_m, 2.5);
  EXPECT_DOUBLE_EQ(options->images[1].distance_m, 3.0);
}

TEST(CalibrateCommandTest, RejectsBadCommandLines) {
  auto error = [](std::initializer_list<const char*> args) {
    const auto options = ParseCalibrateArgs(Args(args));
    EXPECT_EQ(options.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(options.status().message());
  };
  EXPECT_THAT(error({"a.jpg=2"}), HasSubstr("--out"));
  EXPECT_THAT(error({"--out", "p.txt"}), HasSubstr("IMAGE=DISTANCE_M"));
  EXPECT_THAT(error({"--out", "p.txt", "a.jpg"}), HasSubstr("expected IMAGE=DISTANCE_M"));
  EXPECT_THAT(error({"--out", "p.txt", "a.jpg=-2"}), HasSubstr("positive number of metres"));
  EXPECT_THAT(error({"--out", "p.txt", "a.jpg=two"}), HasSubstr("positive number of metres"));
  EXPECT_THAT(error({"--out", "p.txt", "--hfov", "200", "a.jpg=2"}), HasSubstr("--hfov"));
  EXPECT_THAT(error({"--out", "p.txt", "--bogus", "a.jpg=2"}), HasSubstr("unknown option"));
  EXPECT_THAT(error({"--out"}), HasSubstr("--out needs"));
  EXPECT_THAT(error({"--out", "p.txt", "--pick", "tallest", "a.jpg=2"}), HasSubstr("--pick"));
  EXPECT_THAT(error({"--out", "p.txt", "--force=yes", "a.jpg=2"}), HasSubstr("no value"));
}

TEST(CalibrateCommandTest, BuildsAProfileFromTheLargestPersonOfEachImage) {
  CalibrateOptions options;
  options.pick = PersonPick::kLargest;
  for (double d : {2.0, 3.0, 3.0, 5.0, 8.0}) {
    options.images.push_back({"at" + std::to_string(d) + ".jpg", d});
  }
  std::ostringstream log;
  const auto profile = Calibrate(options, FakeAnalyze, log);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->image_width(), 640);
  EXPECT_EQ(profile->distances_m(), (std::vector<double>{2, 3, 5, 8}));
  EXPECT_THAT(log.str(), HasSubstr("2 people, measured #1"));
  // Every image placed back at its distance with the new profile.
  EXPECT_THAT(log.str(), HasSubstr("at3.000000.jpg: given 3.00 m, estimated 3.00 m, error +0.00 m"));
  const auto position =
      geometry::EstimatePosition(Project(PepperCamera(), FacingCameraAt(4.0, 0.1)), *profile,
                                 PepperCamera(), geometry::PositionConfig());
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->distance, 4.0, 0.03 * 4.0);
}

TEST(CalibrateCommandTest, SeveralPeopleAreRefusedUnlessPicked) {
  CalibrateOptions options;
  options.images = {{"at2.jpg", 2.0}, {"at3.jpg", 3.0}};
  std::ostringstream log;
  const auto refused = Calibrate(options, FakeAnalyze, log);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.status().message()),
              HasSubstr("at2.jpg: 2 people in view; calibration measures one person"));
  // The bystander is smaller and off to the side: both picks take the adult.
  for (PersonPick pick : {PersonPick::kLargest, PersonPick::kCentre}) {
    options.pick = pick;
    EXPECT_TRUE(Calibrate(options, FakeAnalyze, log).ok());
    EXPECT_THAT(log.str(), HasSubstr("at3.jpg (3 m): 2 people, measured #1"));
  }
}

// The profile had left_thigh 69 px at 2.6 m and 99 px at 3 m and
// placed 2.6 m at 0.84 m: such a limb is left out, the rest still calibrates.
TEST(CalibrateCommandTest, ALimbLongerFartherAwayIsLeftOut) {
  CalibrateOptions options;
  options.images = {{"alone_at2.jpg", 2.0}, {"longthigh_alone_at3.jpg", 3.0}, {"alone_at4.jpg", 4.0}};
  std::ostringstream log;
  const auto profile = Calibrate(options, FakeAnalyze, log);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_FALSE(profile->HasLimb(geometry::Limb::kLeftThigh));
  EXPECT_TRUE(profile->HasLimb(geometry::Limb::kRightThigh));
  EXPECT_THAT(log.str(), ::testing::ContainsRegex(
                             "warning: left_thigh is [0-9.]+ px at 2 m but [0-9.]+ px at 3 m; a limb "
                             "shrinks with distance \\(length x distance is constant\\), so one of "
                             "them is a bad measurement: left out of the profile"));
  EXPECT_THAT(log.str(), HasSubstr("longthigh_alone_at3.jpg: given 3.00 m, estimated 3.00 m"));
}

TEST(CalibrateCommandTest, ImagesOfDifferentWidthsAreAnError) {
  CalibrateOptions options;
  options.pick = PersonPick::kLargest;
  options.images = {{"at2.jpg", 2.0}, {"wide_at3.jpg", 3.0}};
  std::ostringstream log;
  const auto profile = Calibrate(options, FakeAnalyze, log);
  EXPECT_EQ(profile.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(profile.status().message()),
              HasSubstr("same width: at2.jpg is 640 px wide, wide_at3.jpg 1280 px"));
}

TEST(CalibrateCommandTest, AnImageWithoutAPersonOrUnreadableIsAnError) {
  std::ostringstream log;
  CalibrateOptions options;
  options.pick = PersonPick::kLargest;
  options.images = {{"at2.jpg", 2.0}, {"empty.jpg", 3.0}};
  EXPECT_THAT(std::string(Calibrate(options, FakeAnalyze, log).status().message()),
              HasSubstr("empty.jpg: no person detected"));
  options.images = {{"missing.jpg", 3.0}};
  EXPECT_EQ(Calibrate(options, FakeAnalyze, log).status().code(), absl::StatusCode::kNotFound);
}

TEST(CalibrateCommandTest, CommandWritesAProfileThatLoadsBack) {
  const std::string out = ::testing::TempDir() + "/calibrated_profile.txt";
  std::remove(out.c_str());
  std::vector<std::string> args = {"pmf",       "calibrate", "--out",     out,
                                   "--hfov",    "57.2",      "--pick",    "largest",
                                   "at2.jpg=2", "at4.jpg=4", "at6.jpg=6"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  std::string server_seen;
  const int code =
      RunCalibrateCommand(static_cast<int>(argv.size()), argv.data(),
                          [&server_seen](const std::string& server, double) -> AnalyzeImageFn {
                            server_seen = server;
                            return FakeAnalyze;
                          });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(server_seen, "127.0.0.1:50051");
  const auto profile = geometry::LoadProfile(out);
  ASSERT_TRUE(profile.ok()) << profile.status();
  EXPECT_EQ(profile->distances_m(), (std::vector<double>{2, 4, 6}));
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("#   at4.jpg = 4 m"));

  std::vector<std::string> bad = {"pmf", "calibrate", "at2.jpg=2"};
  std::vector<char*> bad_argv;
  for (std::string& arg : bad) bad_argv.push_back(arg.data());
  EXPECT_EQ(
      RunCalibrateCommand(static_cast<int>(bad_argv.size()), bad_argv.data(),
                          [](const std::string&, double) { return AnalyzeImageFn(FakeAnalyze); }),
      2);
}

}  // namespace
}  // namespace pmf::client
