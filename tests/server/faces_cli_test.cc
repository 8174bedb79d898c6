// `pmf faces ...` and `pmf analyze` against the real pmf-server binary with
// the real models: what a robot developer types, and what they read back.
//
// Photo: face-api sample1.jpg, three women at a bar; the left one (nose at
// (460, 501), tests/pose/labels/photos.txt) is cut out alone to be learned.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pmf/core/paths.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

class FacesCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDataDir();
    std::filesystem::create_directories(dir_);
    const cv::Mat photo =
        cv::imread((core::DataDir() / "face-api" / "sample1.jpg").string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(photo.empty()) << "run scripts/setup";
    group_ = (dir_ / "sample1.jpg").string();
    alone_ = (dir_ / "left_woman.jpg").string();
    ASSERT_TRUE(cv::imwrite(group_, photo));
    ASSERT_TRUE(cv::imwrite(alone_, photo(cv::Rect(120, 150, 620, 750))));
    pid_ =
        Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir_ / "data").string(),
                                  "--port-file=" + (dir_ / "port").string()});
    const std::optional<int> port = ReadPort(dir_ / "port", 60s);
    ASSERT_TRUE(port.has_value()) << "pmf-server did not write its port";
    server_ = "--server=127.0.0.1:" + std::to_string(*port);
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      WaitForExit(pid_, 15s);
    }
    std::filesystem::remove_all(dir_);
  }

  CliRun Faces(std::vector<std::string> args) {
    args.insert(args.begin(), "faces");
    args.push_back(server_);
    args.push_back("--timeout=120");  // the first call may wait for the models
    return Pmf(args);
  }

  std::filesystem::path dir_;
  std::string group_, alone_, server_;
  pid_t pid_ = -1;
};

TEST_F(FacesCliTest, LearnListAnalyzeRenameForget) {
  const CliRun learned = Faces({"learn", "Ada", alone_});
  ASSERT_EQ(learned.exit_code, 0) << learned.output;
  std::smatch id_match;
  const std::regex uuid("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}");
  ASSERT_TRUE(std::regex_search(learned.output, id_match, uuid)) << learned.output;
  const std::string id = id_match.str();
  EXPECT_THAT(learned.output, HasSubstr("Ada"));

  const CliRun listed = Faces({"list"});
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  EXPECT_THAT(listed.output, HasSubstr(id + "  Ada  1 embeddings  learned"));
  EXPECT_THAT(listed.output, HasSubstr("1 identity"));

  // The summary names her; the two other women are learned as strangers.
  const CliRun analyzed = Pmf({"analyze", group_, server_});
  EXPECT_EQ(analyzed.exit_code, 0) << analyzed.output;
  EXPECT_THAT(analyzed.output, HasSubstr("face: Ada (distance"));
  EXPECT_THAT(analyzed.output, HasSubstr("face: stranger "));

  const CliRun renamed = Faces({"rename", id, "Ada Lovelace"});
  EXPECT_EQ(renamed.exit_code, 0) << renamed.output;
  EXPECT_THAT(renamed.output, HasSubstr("Ada Lovelace"));

  const CliRun forgot = Faces({"forget", id});
  EXPECT_EQ(forgot.exit_code, 0) << forgot.output;
  EXPECT_THAT(forgot.output, HasSubstr("forgot " + id + ": "));
  const CliRun after = Faces({"list"});
  EXPECT_THAT(after.output, ::testing::Not(HasSubstr(id)));
  EXPECT_THAT(after.output, HasSubstr("2 identities"));  // the strangers stay
}

TEST_F(FacesCliTest, FailuresSayWhatIsWrong) {
  const CliRun several = Faces({"learn", "Who", group_});
  EXPECT_EQ(several.exit_code, 1) << several.output;
  EXPECT_THAT(several.output, HasSubstr("usable faces"));
  const CliRun missing = Faces({"learn", "Who", (dir_ / "no-such.jpg").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("no-such.jpg"));
  const CliRun unknown = Faces({"forget", "00000000-0000-4000-8000-000000000000"});
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_THAT(unknown.output, HasSubstr("NOT_FOUND"));
  const CliRun usage = Pmf({"faces", "rename", "only-an-id"});
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
  EXPECT_THAT(usage.output, HasSubstr("bad arguments for 'faces rename'"));
  const CliRun off = Faces({"auto-learn", "off"});
  EXPECT_EQ(off.exit_code, 0) << off.output;
  EXPECT_THAT(off.output, HasSubstr("auto-learn off"));
}

}  // namespace
}  // namespace pmf::server::testing
