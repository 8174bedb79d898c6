// `pmf video` against the real pmf-server binary with the real models, on
// opencv's vtest.avi (768x576, 10 fps, pedestrians walking through a hall).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>
#include <grpcpp/grpcpp.h>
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

using google::protobuf::Struct;
using google::protobuf::Value;

// A pmf-server process on a free port for the whole suite of one test.
class VideoRunsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDataDir();
    std::filesystem::create_directories(dir_);
    pid_ =
        Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir_ / "data").string(),
                                  "--port-file=" + (dir_ / "port").string()});
    const std::optional<int> port = ReadPort(dir_ / "port", 60s);
    ASSERT_TRUE(port.has_value());
    address_ = "127.0.0.1:" + std::to_string(*port);
    video_ = (core::DataDir() / "opencv" / "vtest.avi").string();
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      WaitForExit(pid_, 15s);
    }
    std::filesystem::remove_all(dir_);
  }

  CliRun Video(std::vector<std::string> args, bool with_stderr = true) {
    args.insert(args.begin(), {"video", video_});
    args.push_back("--server=" + address_);
    return RunProgram(PMF_CLIENT_BINARY, args, with_stderr);
  }

  // Every line of `output` as a JSON object; fails the test on one that is not.
  static std::vector<Struct> JsonLines(const std::string& output) {
    std::vector<Struct> lines;
    std::istringstream in(output);
    for (std::string line; std::getline(in, line);) {
      Struct parsed;
      EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(line, &parsed).ok()) << line;
      lines.push_back(parsed);
    }
    return lines;
  }

  static std::set<std::string> TrackIds(const std::vector<Struct>& lines) {
    std::set<std::string> ids;
    for (const Struct& line : lines) {
      for (const Value& person : line.fields().at("people").list_value().values()) {
        ids.insert(person.struct_value().fields().at("track_id").string_value());
      }
    }
    return ids;
  }

  // The latest last_seen of any track of `stream` on the server.
  google::protobuf::Timestamp LastSeen(const std::string& stream) {
    auto stub = pmf::v1::PeopleManagement::NewStub(
        grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 30s);
    pmf::v1::ListTrackedPeopleRequest request;
    request.set_stream_id(stream);
    pmf::v1::ListTrackedPeopleResponse response;
    const grpc::Status status = stub->ListTrackedPeople(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    google::protobuf::Timestamp latest;
    for (const auto& person : response.people()) {
      if (person.last_seen().seconds() > latest.seconds()) latest = person.last_seen();
    }
    return latest;
  }

  std::filesystem::path dir_;
  std::string address_, video_;
  pid_t pid_ = -1;
};

TEST_F(VideoRunsTest, JsonLinesCarryEveryFieldOfEveryFrame) {
  const CliRun run = Video({"--max-frames=12", "--json", "--timeout=300"}, /*with_stderr=*/false);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<Struct> lines = JsonLines(run.output);
  ASSERT_EQ(lines.size(), 12u) << run.output;
  int people = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& fields = lines[i].fields();
    EXPECT_EQ(fields.at("frame").number_value(), static_cast<double>(i));
    EXPECT_NEAR(fields.at("time_s").number_value(), i / 10.0, 1e-3) << "vtest.avi is 10 fps";
    EXPECT_GT(fields.at("latency_ms").number_value(), 0.0);
    EXPECT_THAT(fields.at("stream_id").string_value(), ::testing::StartsWith("vtest.avi-"));
    for (const Value& person : fields.at("people").list_value().values()) {
      const auto& p = person.struct_value().fields();
      ++people;
      EXPECT_EQ(p.at("track_id").string_value().size(), 36u);
      EXPECT_GT(p.at("box").struct_value().fields().at("height").number_value(), 0.0);
      EXPECT_TRUE(p.contains("x") && p.contains("y") && p.contains("posture"));
    }
  }
  EXPECT_GT(people, 12) << "several walkers per frame";
}

TEST_F(VideoRunsTest, EachRunIsAFreshStream) {
  const CliRun first = Video({"--max-frames=10", "--json"}, /*with_stderr=*/false);
  const CliRun second = Video({"--max-frames=10", "--json"}, /*with_stderr=*/false);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const std::vector<Struct> a = JsonLines(first.output), b = JsonLines(second.output);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_NE(a[0].fields().at("stream_id").string_value(),
            b[0].fields().at("stream_id").string_value());
  const std::set<std::string> ids_a = TrackIds(a), ids_b = TrackIds(b);
  ASSERT_FALSE(ids_b.empty());
  std::vector<std::string> shared;
  std::set_intersection(ids_a.begin(), ids_a.end(), ids_b.begin(), ids_b.end(),
                        std::back_inserter(shared));
  EXPECT_TRUE(shared.empty()) << "the second run continued " << shared.size()
                              << " tracks of the first";
}

TEST_F(VideoRunsTest, AReusedStreamNeverSeesTimeGoBack) {
  const auto before = google::protobuf::util::TimeUtil::GetCurrentTime();
  ASSERT_EQ(Video({"--max-frames=5", "--stream-id=hall"}).exit_code, 0);
  const google::protobuf::Timestamp first = LastSeen("hall");
  // Frame times are the run's wall-clock start + video time, not video time
  // from 0 (which a second run would have sent again).
  EXPECT_GE(first.seconds(), before.seconds());
  ASSERT_EQ(Video({"--max-frames=5", "--stream-id=hall"}).exit_code, 0);
  EXPECT_GT(LastSeen("hall").seconds() * 1000000000LL + LastSeen("hall").nanos(),
            first.seconds() * 1000000000LL + first.nanos());
}

TEST_F(VideoRunsTest, StartAndEverySelectTheFrames) {
  const std::string csv = (dir_ / "tracks.csv").string();
  const CliRun run =
      Video({"--start=1.5", "--every=5", "--max-frames=4", "--json", "--tracks-csv", csv},
            /*with_stderr=*/false);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<Struct> lines = JsonLines(run.output);
  ASSERT_EQ(lines.size(), 4u) << run.output;
  int people = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i].fields().at("frame").number_value(), 15.0 + 5.0 * i);
    EXPECT_NEAR(lines[i].fields().at("time_s").number_value(), 1.5 + 0.5 * i, 1e-3);
    people += lines[i].fields().at("people").list_value().values_size();
  }
  std::ifstream in(csv);
  std::string header;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header,
            "frame,time_s,latency_ms,track_id,box_x,box_y,box_width,box_height,x,y,posture");
  int rows = 0;
  for (std::string row; std::getline(in, row); ++rows) {
    EXPECT_THAT(row, ::testing::MatchesRegex("(15|20|25|30),[0-9.]+,[0-9.]+,[0-9a-f-]{36},.*"));
  }
  EXPECT_EQ(rows, people) << "one row per person per frame";
}

TEST_F(VideoRunsTest, ProgressShowsEtaLatencyAndTheCurrentPeople) {
  const CliRun run = Video({"--max-frames=10"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // Without a terminal: a plain line every 10 %.
  EXPECT_THAT(run.output, ::testing::ContainsRegex(
                              "pmf video: 10/10 frames, [0-9.]+ fps, [0-9]+ ms/frame, [0-9]+ "
                              "(person|people), ETA 0:00"));
  EXPECT_THAT(run.output, ::testing::ContainsRegex("stream: vtest\\.avi-[0-9a-f]{8}"));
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
  // One line of ours, no OpenCV or GStreamer warnings around it.
  EXPECT_EQ(missing.output, "pmf: cannot open video /no/such/video.avi: no such file\n");
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  const std::string junk = (dir / "junk.avi").string();
  std::ofstream(junk) << "not a video at all";
  const CliRun corrupt = Pmf({"video", junk, "--server=127.0.0.1:1"});
  EXPECT_EQ(corrupt.exit_code, 1);
  EXPECT_EQ(corrupt.output, "pmf: cannot open video " + junk + ": not a video OpenCV can decode\n");
  std::filesystem::remove_all(dir);
  const CliRun every = Pmf({"video", "x.avi", "--every=0"});
  EXPECT_EQ(every.exit_code, 2);
  EXPECT_THAT(every.output, HasSubstr("--every needs a positive whole number"));
  const CliRun start = Pmf({"video", "x.avi", "--start=-1"});
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_THAT(start.output, HasSubstr("--start needs seconds >= 0"));
  const CliRun help = Pmf({"video", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("--tracks-csv FILE"));
}

}  // namespace
}  // namespace pmf::server::testing
