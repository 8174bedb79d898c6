// `pmf faces ...` and `pmf analyze` against the real pmf-server binary with
// the real models: what a robot developer types, and what they read back.
//
// Photo: face-api sample1.jpg, three women at a bar; the left one (nose at
// (460, 501), tests/pose/labels/photos.txt) is cut out alone to be learned.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <google/protobuf/util/json_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "annotate.h"
#include "pmf/core/paths.h"
#include "tests/server/cli_process.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"
#include "wire_people.h"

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

  // `pmf analyze --json IMAGE ARGS` parsed back into the response.
  pmf::v1::AnalyzeResponse AnalyzeJson(const std::string& image,
                                       std::vector<std::string> args = {}) {
    args.insert(args.begin(), {"analyze", image, "--json", server_, "--timeout=120"});
    const CliRun run = RunProgram(PMF_CLIENT_BINARY, args, /*with_stderr=*/false);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    pmf::v1::AnalyzeResponse response;
    EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(run.output, &response).ok())
        << run.output;
    return response;
  }

  // `pmf faces list --json`, one identity a line.
  std::vector<pmf::v1::FaceIdentity> ListJson() {
    const CliRun run = RunProgram(PMF_CLIENT_BINARY, {"faces", "list", "--json", server_},
                                  /*with_stderr=*/false);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    std::vector<pmf::v1::FaceIdentity> faces;
    std::istringstream in(run.output);
    for (std::string line; std::getline(in, line);) {
      pmf::v1::FaceIdentity face;
      EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(line, &face).ok()) << line;
      faces.push_back(face);
    }
    return faces;
  }

  std::filesystem::path dir_;
  std::string group_, alone_, server_;
  pid_t pid_ = -1;
};

// The left woman's face box (her nose at (460, 501)) as `--box=X,Y,W,H`.
std::string LeftWomansFace(const pmf::v1::AnalyzeResponse& response) {
  for (const pmf::v1::Person& person : response.people()) {
    const pmf::v1::BoundingBox& box = person.face().bbox();
    if (person.has_face() && box.x() < 460 && 460 < box.x() + box.width() && box.y() < 501 &&
        501 < box.y() + box.height()) {
      return "--box=" + std::to_string(box.x()) + "," + std::to_string(box.y()) + "," +
             std::to_string(box.width()) + "," + std::to_string(box.height());
    }
  }
  return "";
}

TEST_F(FacesCliTest, LearnByBoxListAsJsonAndIdPrefixes) {
  // Several faces: --box picks one.
  const std::string box = LeftWomansFace(AnalyzeJson(group_));
  ASSERT_FALSE(box.empty()) << "no face around the left woman's nose";
  const CliRun learned = Faces({"learn", "Ada", group_, box});
  ASSERT_EQ(learned.exit_code, 0) << learned.output;
  EXPECT_THAT(learned.output, HasSubstr("Ada"));

  const std::vector<pmf::v1::FaceIdentity> faces = ListJson();
  ASSERT_EQ(faces.size(), 3u) << "Ada and the two strangers Analyze learned";
  std::string ada, stranger;
  for (const auto& face : faces) (face.name() == "Ada" ? ada : stranger) = face.identity_id();
  ASSERT_FALSE(ada.empty());

  const CliRun renamed = Faces({"rename", ada.substr(0, 8), "Ada Lovelace"});
  EXPECT_EQ(renamed.exit_code, 0) << renamed.output;
  EXPECT_THAT(renamed.output, HasSubstr(ada + "  Ada Lovelace"));
  const CliRun forgot = Faces({"forget", stranger.substr(0, 5)});
  EXPECT_EQ(forgot.exit_code, 0) << forgot.output;
  EXPECT_THAT(forgot.output, HasSubstr("forgot " + stranger + ": "));

  // More strangers until two ids share their first digit (16 digits: at most
  // 17 identities); that digit alone is ambiguous.
  std::string shared;
  for (const auto& entry :
       std::filesystem::directory_iterator(core::DataDir() / "dlib" / "faces")) {
    if (entry.path().extension() != ".jpg") continue;  // the folder holds dlib's XML labels too
    AnalyzeJson(entry.path().string());
    std::set<char> seen;
    for (const auto& face : ListJson()) {
      if (!seen.insert(face.identity_id()[0]).second) shared = face.identity_id().substr(0, 1);
    }
    if (!shared.empty()) break;
  }
  ASSERT_FALSE(shared.empty()) << "dlib's group photos gave too few faces";
  const CliRun ambiguous = Faces({"forget", shared});
  EXPECT_EQ(ambiguous.exit_code, 1) << ambiguous.output;
  EXPECT_THAT(ambiguous.output,
              ::testing::ContainsRegex("'" + shared + "' is the start of [0-9]+ identities: " +
                                       shared + "[0-9a-f-]{35} " + shared));
  EXPECT_EQ(std::count(ambiguous.output.begin(), ambiguous.output.end(), '\n'), 1);
}

// The labels `pmf analyze --annotate` draws on the real photo, at full size,
// downscaled to 320 px and as a small crop: inside the image and apart.
TEST_F(FacesCliTest, LabelsOfRealPhotosStayInsideAndApart) {
  ASSERT_EQ(Faces({"learn", "Ada", alone_}).exit_code, 0);
  const cv::Mat photo = cv::imread(group_);
  cv::Mat small, crop;
  cv::resize(photo, small, {320, 213}, 0, 0, cv::INTER_AREA);
  cv::resize(photo(cv::Rect(600, 150, 700, 500)), crop, {}, 0.4, 0.4, cv::INTER_AREA);
  const std::string small_path = (dir_ / "small.jpg").string();
  const std::string crop_path = (dir_ / "crop.jpg").string();
  ASSERT_TRUE(cv::imwrite(small_path, small));
  ASSERT_TRUE(cv::imwrite(crop_path, crop));
  for (const std::string& image : {group_, small_path, crop_path}) {
    const pmf::v1::AnalyzeResponse response = AnalyzeJson(image);
    ASSERT_GT(response.people_size(), 0) << image;
    const cv::Size size(response.image_width(), response.image_height());
    const client::LabelLayout layout = client::LayOutLabels(size, client::ToDomain(response));
    std::vector<cv::Rect> rects;
    std::string texts;
    for (const auto& tag : layout.tags) {
      rects.push_back(tag.rect);
      texts += tag.text + "\n";
    }
    if (!layout.legend.empty()) rects.push_back(layout.legend_rect);
    const cv::Rect frame(0, 0, size.width, size.height);
    for (std::size_t i = 0; i < rects.size(); ++i) {
      EXPECT_EQ(rects[i] & frame, rects[i]) << image << ": rect " << i << " leaves the image";
      for (std::size_t j = i + 1; j < rects.size(); ++j) {
        EXPECT_EQ((rects[i] & rects[j]).area(), 0) << image << ": " << i << " on " << j;
      }
    }
    if (image == group_) {
      EXPECT_THAT(texts, HasSubstr(" Ada ")) << "her name on her label";
    }
    const CliRun drawn =
        Pmf({"analyze", image, "--annotate", (dir_ / "out").string(), "--no-clothing", server_});
    EXPECT_EQ(drawn.exit_code, 0) << drawn.output;
  }
}

TEST_F(FacesCliTest, ProfileAndFieldOfViewReachTheServer) {
  const pmf::v1::AnalyzeResponse narrow = AnalyzeJson(group_, {"--hfov=40"});
  const pmf::v1::AnalyzeResponse wide = AnalyzeJson(group_, {"--hfov", "90"});
  ASSERT_GT(narrow.people_size(), 0);
  ASSERT_EQ(narrow.people_size(), wide.people_size());
  // The same limbs span fewer degrees in a narrow view: the person is farther.
  EXPECT_GT(narrow.people(0).position().distance(), wide.people(0).position().distance());
  const CliRun unknown = Pmf({"analyze", group_, "--profile", "no-such-profile", server_});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.output, HasSubstr("NOT_FOUND"));
  EXPECT_THAT(unknown.output, HasSubstr("no-such-profile"));
  const CliRun bad = Pmf({"analyze", group_, "--hfov=200", server_});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--hfov needs degrees between 0 and 180"));
}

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
  EXPECT_THAT(listed.output, HasSubstr(id + "  Ada  1 embedding  learned"));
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
