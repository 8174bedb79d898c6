// `pmf video` against the real pmf-server binary with the real models, on
// opencv's vtest.avi (768x576, 10 fps, pedestrians walking through a hall).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

TEST(VideoCliTest, TracksTheWalkersAndWritesTheAnnotatedVideo) {
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  const pid_t pid =
      Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir / "data").string(),
                                "--port-file=" + (dir / "port").string()});
  const std::optional<int> port = ReadPort(dir / "port", 60s);
  ASSERT_TRUE(port.has_value());
  const std::string video = (core::DataDir() / "opencv" / "vtest.avi").string();
  const std::string out = (dir / "tracks.avi").string();
  const CliRun run = Pmf({"video", video, "--max-frames=60", "--annotate", out,
                          "--server=127.0.0.1:" + std::to_string(*port)});
  kill(pid, SIGTERM);
  WaitForExit(pid, 15s);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::printf("%s", run.output.c_str());
  std::smatch numbers;
  ASSERT_TRUE(std::regex_search(
      run.output, numbers,
      std::regex(R"(vtest\.avi: 60 frames, (\d+) detections, (\d+) tracks, mean track length)")))
      << run.output;
  const int detections = std::stoi(numbers[1]), tracks = std::stoi(numbers[2]);
  EXPECT_GT(detections, 60) << "several walkers per frame";
  EXPECT_GT(tracks, 0);
  EXPECT_LT(tracks * 4, detections) << "tracks last several frames";
  EXPECT_THAT(run.output, HasSubstr("annotated: " + out));
  cv::VideoCapture written(out);
  ASSERT_TRUE(written.isOpened());
  EXPECT_EQ(static_cast<int>(written.get(cv::CAP_PROP_FRAME_COUNT)), 60);
  EXPECT_EQ(static_cast<int>(written.get(cv::CAP_PROP_FRAME_WIDTH)), 768);
  std::filesystem::remove_all(dir);
}

TEST(VideoCliTest, BadArgumentsAndFilesSaySo) {
  const CliRun none = Pmf({"video"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.output, HasSubstr("video needs a file"));
  const CliRun frames = Pmf({"video", "x.avi", "--max-frames=0"});
  EXPECT_EQ(frames.exit_code, 2);
  EXPECT_THAT(frames.output, HasSubstr("--max-frames"));
  const CliRun missing = Pmf({"video", "/no/such/video.avi", "--server=127.0.0.1:1"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("cannot open video /no/such/video.avi"));
}

}  // namespace
}  // namespace pmf::server::testing
