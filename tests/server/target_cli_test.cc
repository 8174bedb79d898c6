// `pmf target create|list|delete` and `pmf identify` against the real
// pmf-server binary: a turn recorded to disk as the CLI documents it (colour
// frames + <stem>.depth.png, 16-bit millimetres), synthesised from the
// floral shirt of basketball1.png (tests/target_id/labels/appearances.txt).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "synthetic_turn.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

namespace synthetic = target_id::synthetic;
using ::testing::HasSubstr;

cv::Mat Millimetres(const cv::Mat& depth_m) {
  cv::Mat mm;
  depth_m.convertTo(mm, CV_16U, 1000.0);
  return mm;
}

TEST(TargetCliTest, CreateListIdentifyAndDeleteAModel) {
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir / "turn");
  auto appearances = synthetic::LoadAppearances(PMF_IDENTIFY_LABELS, core::DataDir());
  ASSERT_TRUE(appearances.ok()) << appearances.status();
  const synthetic::Appearance* floral = nullptr;
  const synthetic::Appearance* stripes = nullptr;
  for (const auto& appearance : *appearances) {
    if (appearance.name == "hawaiian") floral = &appearance;
    if (appearance.name == "stripes") stripes = &appearance;
  }
  ASSERT_TRUE(floral != nullptr && stripes != nullptr);
  const auto wall =
      synthetic::LoadBackground(core::DataDir() / "face-api" / "sample2.jpg", {640, 480});
  ASSERT_TRUE(wall.ok());
  const auto turn = synthetic::MakeTurn(*floral, *wall, /*frames=*/36, /*seed=*/3);
  for (std::size_t i = 0; i < turn.size(); ++i) {
    const std::string stem = (dir / "turn" / ("frame" + std::to_string(100 + i))).string();
    ASSERT_TRUE(cv::imwrite(stem + ".png", turn[i].bgr));
    ASSERT_TRUE(cv::imwrite(stem + ".depth.png", Millimetres(turn[i].depth_m)));
  }
  // The stranger on the left, the floral shirt on the right, both at 1.5 m.
  synthetic::View view;
  view.distance_m = 1.5;
  const auto left = synthetic::Render(*stripes, *wall, view);
  const auto right = synthetic::Render(*floral, *wall, view);
  cv::Mat bgr, depth;
  cv::hconcat(left.bgr, right.bgr, bgr);
  cv::hconcat(left.depth_m, right.depth_m, depth);
  ASSERT_TRUE(cv::imwrite((dir / "two.png").string(), bgr));
  ASSERT_TRUE(cv::imwrite((dir / "two.depth.png").string(), Millimetres(depth)));
  auto box = [](const core::Box& b, float dx) {
    return "--box=" + std::to_string(b.x + dx) + "," + std::to_string(b.y) + "," +
           std::to_string(b.width) + "," + std::to_string(b.height);
  };

  const pid_t pid =
      Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir / "data").string(),
                                "--port-file=" + (dir / "port").string()});
  const std::optional<int> port = ReadPort(dir / "port", 60s);
  ASSERT_TRUE(port.has_value());
  const std::string server = "--server=127.0.0.1:" + std::to_string(*port);

  const CliRun created = Pmf({"target", "create", "floral shirt", (dir / "turn").string(), server});
  EXPECT_EQ(created.exit_code, 0) << created.output;
  std::smatch id;
  ASSERT_TRUE(std::regex_search(created.output, id, std::regex("^([0-9a-f-]{36})  floral shirt")))
      << created.output;
  std::printf("%s", created.output.c_str());
  EXPECT_THAT(created.output, HasSubstr("model images of 36 frames"));
  const CliRun listed = Pmf({"target", "list", server});
  EXPECT_THAT(listed.output, HasSubstr(id[1].str()));
  EXPECT_THAT(listed.output, HasSubstr("1 model"));
  const CliRun identified =
      Pmf({"identify", id[1].str(), (dir / "two.png").string(), "--depth",
           (dir / "two.depth.png").string(), box(left.box, 0), box(right.box, 640), server});
  EXPECT_EQ(identified.exit_code, 0) << identified.output;
  std::printf("%s", identified.output.c_str());
  EXPECT_THAT(identified.output, ::testing::ContainsRegex("candidate 1 [^\n]*<- target"));
  EXPECT_THAT(identified.output,
              ::testing::Not(::testing::ContainsRegex("candidate 0 [^\n]*<- target")));
  // A unique start of the id is enough.
  const CliRun deleted = Pmf({"target", "delete", id[1].str().substr(0, 6), server});
  EXPECT_EQ(deleted.exit_code, 0) << deleted.output;
  EXPECT_THAT(deleted.output, HasSubstr("deleted " + id[1].str()));
  const CliRun again = Pmf({"target", "delete", id[1].str(), server});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.output, HasSubstr("NOT_FOUND"));
  const CliRun no_depth = Pmf({"identify", id[1].str(), (dir / "two.png").string(), server});
  EXPECT_EQ(no_depth.exit_code, 2);
  EXPECT_THAT(no_depth.output, HasSubstr("--depth"));
  const CliRun empty_dir = Pmf({"target", "create", "x", (dir / "data").string(), server});
  EXPECT_EQ(empty_dir.exit_code, 1);
  kill(pid, SIGTERM);
  WaitForExit(pid, 15s);
  std::filesystem::remove_all(dir);
}

// Every subcommand answers --help (also after other arguments) with its usage
// on stdout and exit 0.
TEST(TargetCliTest, EverySubcommandAnswersHelp) {
  const std::vector<std::vector<std::string>> commands = {
      {"analyze", "--help"},        {"health", "--help"},   {"faces", "--help"},
      {"faces", "learn", "--help"}, {"video", "--help"},    {"target", "--help"},
      {"target", "delete", "-h"},   {"identify", "--help"}, {"calibrate", "--help"}};
  for (const auto& args : commands) {
    const CliRun run = RunProgram(PMF_CLIENT_BINARY, args, /*with_stderr=*/false);
    EXPECT_EQ(run.exit_code, 0) << args[0] << " " << args[1] << ": " << run.output;
    EXPECT_THAT(run.output, ::testing::StartsWith("usage: pmf")) << args[0];
  }
  // A usage error is one line on stderr, pointing at --help.
  const CliRun bad = Pmf({"target", "delete"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "pmf: bad arguments for 'target delete' (see pmf target --help)\n");
}

}  // namespace
}  // namespace pmf::server::testing
