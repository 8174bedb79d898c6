// The operator console in a real browser (issue 24, acceptance 1 and 2):
// the real pmf-server (watch.enabled) and pmf-console binaries, real
// vtest.avi frames replayed by `pmf video`, a real face learned by `pmf faces
// learn`, and Debian's headless Chromium driven by puppeteer-core
// (browser/console_pages.js) reading the pages as a person sees them.
// Screenshots: <build>/test-artefacts/console-*.png.
//
// vtest.avi: opencv's 768x576 10 fps hall with several pedestrians walking.
// Photo: face-api sample1.jpg, its left woman cut out alone (as
// tests/server/faces_cli_test.cc does).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <httplib.h>
#include <opencv2/imgcodecs.hpp>

#include "client_rpc.h"
#include "pmf/core/paths.h"
#include "pmf/v1/people_service.grpc.pb.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"

namespace pmf::console {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;
// The child-process helpers of the server tests (Spawn, ReadPort, RunProgram, ...).
using namespace server::testing;

constexpr char kStream[] = "console-vtest";
// [frames] of vtest.avi replayed: 3 s, enough for tracks to settle.
constexpr int kFrames = 30;
constexpr char kToken[] = "console-test-token";

Struct ParseJson(const std::string& text) {
  Struct parsed;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &parsed).ok()) << text;
  return parsed;
}

std::string Field(const Struct& object, const std::string& key) {
  const auto found = object.fields().find(key);
  return found == object.fields().end() ? "" : found->second.string_value();
}

class ConsoleBrowserTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("pmf-console-test-" + std::to_string(getpid())));
    std::filesystem::create_directories(*dir_);
    std::ofstream(*dir_ / "config.json") << R"({"watch": {"enabled": true}})";
    std::ofstream(*dir_ / "token") << kToken << "\n";
    server_pid_ = Spawn(
        PMF_SERVER_BINARY,
        {"--listen", "127.0.0.1:0", "--data-dir", (*dir_ / "data").string(), "--config",
         (*dir_ / "config.json").string(), "--port-file=" + (*dir_ / "server-port").string()});
    const std::optional<int> port = ReadPort(*dir_ / "server-port", 60s);
    if (!port) return;
    server_ = new std::string("127.0.0.1:" + std::to_string(*port));
    console_pid_ = Spawn(PMF_CONSOLE_BINARY, {"--listen", "127.0.0.1:0", "--server", *server_,
                                              "--port-file", (*dir_ / "console-port").string()});
    guarded_pid_ = Spawn(PMF_CONSOLE_BINARY, {"--listen", "127.0.0.1:0", "--server", *server_,
                                              "--token-file", (*dir_ / "token").string(),
                                              "--port-file", (*dir_ / "guarded-port").string()});
    console_port_ = ReadPort(*dir_ / "console-port", 20s).value_or(0);
    guarded_port_ = ReadPort(*dir_ / "guarded-port", 20s).value_or(0);
  }
  static void TearDownTestSuite() {
    for (pid_t pid : {guarded_pid_, console_pid_, server_pid_}) {
      if (pid <= 0) continue;
      kill(pid, SIGTERM);
      WaitForExit(pid, 15s);
    }
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete server_;
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "pmf-server did not write its port";
    ASSERT_GT(console_port_, 0) << "pmf-console did not write its port";
    ASSERT_TRUE(std::filesystem::exists(PuppeteerModules() / "puppeteer-core"))
        << "puppeteer-core is missing: run scripts/setup";
    std::filesystem::create_directories(PMF_ARTEFACT_DIR);
  }

  static std::filesystem::path PuppeteerModules() {
    return core::CacheDir() / "puppeteer" / "node_modules";
  }
  static std::string Url(int port) { return "http://127.0.0.1:" + std::to_string(port); }
  static std::string Artefact(const std::string& name) {
    return (std::filesystem::path(PMF_ARTEFACT_DIR) / name).string();
  }

  // console_pages.js ARGS in headless Chromium; its JSON line parsed.
  Struct Browse(const std::vector<std::string>& args) {
    std::vector<std::string> command = {"NODE_PATH=" + PuppeteerModules().string(), "node",
                                        PMF_CONSOLE_PAGES_JS};
    command.insert(command.end(), args.begin(), args.end());
    const CliRun run = RunProgram("env", command, /*with_stderr=*/true);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    // The script's one JSON line is its last; Chromium may log before it.
    std::string last;
    std::istringstream lines(run.output);
    for (std::string line; std::getline(lines, line);) {
      if (line.starts_with("{")) last = line;
    }
    return ParseJson(last);
  }

  std::unique_ptr<pmf::v1::PeopleManagement::Stub> Stub() const {
    return pmf::v1::PeopleManagement::NewStub(client::MakeChannel(*server_));
  }

  static std::filesystem::path* dir_;
  static std::string* server_;
  static pid_t server_pid_, console_pid_, guarded_pid_;
  static int console_port_, guarded_port_;
};

std::filesystem::path* ConsoleBrowserTest::dir_ = nullptr;
std::string* ConsoleBrowserTest::server_ = nullptr;
pid_t ConsoleBrowserTest::server_pid_ = -1;
pid_t ConsoleBrowserTest::console_pid_ = -1;
pid_t ConsoleBrowserTest::guarded_pid_ = -1;
int ConsoleBrowserTest::console_port_ = 0;
int ConsoleBrowserTest::guarded_port_ = 0;

// The live page after a replay: the stream's newest watched frame, each of
// its people listed with the track id the stream's own client got for that
// frame, and each box drawn over the image in the track's colour.
TEST_F(ConsoleBrowserTest, LivePageShowsTheReplayedPeopleBoxedWithTheirTrackIds) {
  const std::string video = (core::DataDir() / "opencv" / "vtest.avi").string();
  ASSERT_TRUE(std::filesystem::exists(video)) << "run scripts/setup";
  const CliRun replay =
      RunProgram(PMF_CLIENT_BINARY,
                 {"video", video, "--json", "--stream-id", kStream,
                  "--max-frames=" + std::to_string(kFrames), "--server", *server_, "--timeout=300"},
                 /*with_stderr=*/false);
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  // What the stream's client got, frame by frame: line i is frame_number i + 1.
  std::vector<std::set<std::string>> sent;
  std::istringstream lines(replay.output);
  for (std::string line; std::getline(lines, line);) {
    std::set<std::string>& ids = sent.emplace_back();
    const Struct frame = ParseJson(line);  // kept: the loop below reads into it
    for (const Value& person : frame.fields().at("people").list_value().values()) {
      ids.insert(Field(person.struct_value(), "track_id"));
    }
  }
  ASSERT_EQ(sent.size(), static_cast<std::size_t>(kFrames));

  const Struct seen = Browse({"--url", Url(console_port_), "--check", "live", "--stream", kStream,
                              "--screenshot", Artefact("console-live.png")});
  const int frame_number = static_cast<int>(seen.fields().at("frame_number").number_value());
  ASSERT_GE(frame_number, 1);
  ASSERT_LE(frame_number, kFrames);
  std::set<std::string> shown;
  for (const Value& person : seen.fields().at("people").list_value().values()) {
    const Struct& fields = person.struct_value();
    shown.insert(Field(fields, "track_id"));
    EXPECT_TRUE(fields.fields().at("box_drawn").bool_value())
        << Field(fields, "label") << ": no box in its track's colour on the canvas";
    EXPECT_THAT(Field(fields, "label"),
                ::testing::StartsWith(Field(fields, "track_id").substr(0, 4)));
  }
  EXPECT_GE(shown.size(), 2u) << "vtest.avi shows several walkers";
  EXPECT_EQ(shown, sent[frame_number - 1]) << "frame " << frame_number;
  EXPECT_GT(seen.fields().at("canvas_width").number_value(), 0);
  EXPECT_TRUE(seen.fields().at("page_errors").list_value().values().empty());

  // Every shown track is one the server's tracker holds for the stream.
  grpc::ClientContext context;
  pmf::v1::ListTrackedPeopleRequest request;
  request.set_stream_id(kStream);
  pmf::v1::ListTrackedPeopleResponse tracks;
  ASSERT_TRUE(Stub()->ListTrackedPeople(&context, request, &tracks).ok());
  std::set<std::string> tracked;
  for (const pmf::v1::TrackedPerson& person : tracks.people()) tracked.insert(person.track_id());
  for (const std::string& id : shown) EXPECT_TRUE(tracked.contains(id)) << id;
}

// The gallery after LearnFace: the name and a thumbnail that loaded; Forget
// on the page, its confirmation accepted, removes the face from the server.
TEST_F(ConsoleBrowserTest, GalleryShowsALearnedFaceAndForgetFromThePageRemovesIt) {
  const cv::Mat photo =
      cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  const std::string alone = (*dir_ / "left_woman.jpg").string();
  ASSERT_TRUE(cv::imwrite(alone, photo(cv::Rect(120, 150, 620, 750))));
  const CliRun learn = RunProgram(
      PMF_CLIENT_BINARY, {"faces", "learn", "Ada", alone, "--server", *server_, "--timeout=120"});
  ASSERT_EQ(learn.exit_code, 0) << learn.output;

  const Struct seen = Browse({"--url", Url(console_port_), "--check", "gallery", "--name", "Ada",
                              "--screenshot", Artefact("console-gallery.png")});
  EXPECT_EQ(Field(seen, "name"), "Ada");
  EXPECT_GT(seen.fields().at("thumbnail_width").number_value(), 0) << "the thumbnail loaded";
  EXPECT_THAT(Field(seen, "confirmation"), ::testing::HasSubstr("Forget Ada?"));
  EXPECT_TRUE(seen.fields().at("page_errors").list_value().values().empty());

  grpc::ClientContext context;
  pmf::v1::ListFacesResponse faces;
  ASSERT_TRUE(Stub()->ListFaces(&context, pmf::v1::ListFacesRequest(), &faces).ok());
  for (const pmf::v1::FaceIdentity& face : faces.faces()) EXPECT_NE(face.name(), "Ada");
}

// A console given --token-file: every call is 401 without the token, the
// browser gets the login page and, with the token, the console.
TEST_F(ConsoleBrowserTest, WithATokenTheApiIs401AndTheLoginPageLetsIn) {
  ASSERT_GT(guarded_port_, 0) << "the console with a token did not write its port";
  httplib::Client http("127.0.0.1", guarded_port_);
  EXPECT_EQ(http.Get("/api/faces")->status, 401);
  EXPECT_EQ(http.Get("/api/streams")->status, 401);
  EXPECT_EQ(http.Get("/api/faces", {{"Authorization", std::string("Bearer ") + kToken}})->status,
            200);

  const Struct seen = Browse({"--url", Url(guarded_port_), "--check", "login", "--token", kToken});
  EXPECT_EQ(seen.fields().at("first_status").number_value(), 401);
  EXPECT_TRUE(seen.fields().at("login_shown").bool_value());
  EXPECT_TRUE(seen.fields().at("console_shown").bool_value());
}

}  // namespace
}  // namespace pmf::console
