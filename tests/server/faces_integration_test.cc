// Faces through the real server with the real pose and dlib models: learn a
// person by name, find them again, strangers learned on their own, errors,
// rename / forget, concurrency, a SIGKILL of the real pmf-server binary, its
// files' permissions and --wipe.
//
// Photos: face-api sample1.jpg (three women at a bar; noses at (460, 501),
// (915, 566), (1541, 331): tests/pose/labels/photos.txt). "Another photo of the
// same people": the same photo mirrored and scaled to 60 %, a different image
// of each face (the embedding is not mirror-invariant); the packages this
// project may use hold no second photo of the same person with a body.
#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pmf/core/paths.h"
#include "tests/server/sample1.h"
#include "tests/server/server_process.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using ::testing::HasSubstr;

std::string Jpeg(const cv::Mat& image) { return JpegOf(image, 92); }

// The whole photo mirrored and scaled to 60 %; `MirroredPoint` maps a point.
constexpr double kScale = 0.6;
cv::Mat Mirrored(const cv::Mat& sample1) {
  cv::Mat flipped, small;
  cv::flip(sample1, flipped, 1);
  cv::resize(flipped, small, {}, kScale, kScale, cv::INTER_AREA);
  return small;
}
cv::Point2f MirroredPoint(cv::Point2f p, int width) {
  return {static_cast<float>((width - p.x) * kScale), static_cast<float>(p.y * kScale)};
}

const cv::Point2f kLeftNose(460, 501), kMiddleNose(915, 566), kRightNose(1541, 331);

// The response's person whose nose is nearest `nose`.
const pmf::v1::Person* Nearest(const pmf::v1::AnalyzeResponse& response, cv::Point2f nose) {
  const pmf::v1::Person* best = nullptr;
  double best_d = 1e18;
  for (const pmf::v1::Person& p : response.people()) {
    const double d = std::hypot(p.keypoints(0).x() - nose.x, p.keypoints(0).y() - nose.y);
    if (d < best_d) {
      best_d = d;
      best = &p;
    }
  }
  return best;
}

class FacesServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = Sample1();
    ASSERT_FALSE(photo_.empty()) << "run scripts/setup";
    auto started = StartRealModelServer();
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
  }

  grpc::Status Learn(const cv::Mat& image, const std::string& name, pmf::v1::FaceIdentity* out) {
    pmf::v1::LearnFaceRequest request;
    request.mutable_image()->set_encoded(Jpeg(image));
    request.set_name(name);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    return running_.People()->LearnFace(&context, request, out);
  }
  pmf::v1::AnalyzeResponse AnalyzeImage(const cv::Mat& image) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(Jpeg(image));
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status = Analyze(running_, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }
  std::vector<pmf::v1::FaceIdentity> ListFaces() {
    pmf::v1::ListFacesResponse response;
    grpc::ClientContext context;
    EXPECT_TRUE(running_.People()->ListFaces(&context, {}, &response).ok());
    return {response.faces().begin(), response.faces().end()};
  }

  cv::Mat photo_;
  InProcessServer running_;
};

TEST_F(FacesServerTest, ALearnedGuestIsFoundAgainAndNobodyElseGetsTheName) {
  pmf::v1::FaceIdentity ada;
  const grpc::Status learned = Learn(LeftWomanAlone(photo_), "Ada", &ada);
  ASSERT_TRUE(learned.ok()) << learned.error_message();
  EXPECT_EQ(ada.name(), "Ada");
  EXPECT_FALSE(ada.auto_learned());
  EXPECT_GE(ada.num_embeddings(), 1);

  for (const bool mirrored : {false, true}) {
    const cv::Mat image = mirrored ? Mirrored(photo_) : photo_;
    auto at = [&](cv::Point2f p) { return mirrored ? MirroredPoint(p, photo_.cols) : p; };
    const pmf::v1::AnalyzeResponse response = AnalyzeImage(image);
    ASSERT_EQ(response.people_size(), 3) << "mirrored " << mirrored;
    const pmf::v1::Person* left = Nearest(response, at(kLeftNose));
    ASSERT_NE(left, nullptr);
    ASSERT_TRUE(left->has_face()) << "mirrored " << mirrored;
    EXPECT_EQ(left->face().identity_id(), ada.identity_id()) << "mirrored " << mirrored;
    EXPECT_EQ(left->face().name(), "Ada");
    EXPECT_LE(left->face().distance(), 0.6f);
    EXPECT_GT(left->face().confidence(), 0.0f);
    for (const pmf::v1::Person& other : response.people()) {
      if (&other == left) continue;
      EXPECT_NE(other.face().name(), "Ada") << "mirrored " << mirrored;
      EXPECT_NE(other.face().identity_id(), ada.identity_id());
    }
  }
}

TEST_F(FacesServerTest, StrangersAreLearnedOnceAndKeepTheirIdentity) {
  const pmf::v1::AnalyzeResponse first = AnalyzeImage(photo_);
  ASSERT_EQ(first.people_size(), 3);
  std::set<std::string> ids;
  for (const pmf::v1::Person& p : first.people()) {
    ASSERT_TRUE(p.has_face());
    EXPECT_FALSE(p.face().identity_id().empty());
    EXPECT_TRUE(p.face().learned_now());
    EXPECT_TRUE(p.face().name().empty());
    ids.insert(p.face().identity_id());
  }
  EXPECT_EQ(ids.size(), 3u) << "three different women, three identities";

  const pmf::v1::AnalyzeResponse second = AnalyzeImage(Mirrored(photo_));
  for (const cv::Point2f nose : {kLeftNose, kMiddleNose, kRightNose}) {
    const pmf::v1::Person* before = Nearest(first, nose);
    const pmf::v1::Person* after = Nearest(second, MirroredPoint(nose, photo_.cols));
    ASSERT_TRUE(before && after && after->has_face());
    EXPECT_EQ(after->face().identity_id(), before->face().identity_id()) << nose;
    EXPECT_FALSE(after->face().learned_now()) << nose;
  }
  EXPECT_EQ(ListFaces().size(), 3u);
}

TEST_F(FacesServerTest, LearnFaceNeedsExactlyOneUsableFaceAndAName) {
  pmf::v1::FaceIdentity out;
  const grpc::Status several = Learn(photo_, "Who", &out);
  EXPECT_EQ(several.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(several.error_message(), HasSubstr("usable faces"));
  const grpc::Status none = Learn(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(128)), "Nobody", &out);
  EXPECT_EQ(none.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(none.error_message(), HasSubstr("no usable face"));
  const grpc::Status unnamed = Learn(LeftWomanAlone(photo_), "", &out);
  EXPECT_EQ(unnamed.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(ListFaces().empty());
}

TEST_F(FacesServerTest, RenameAndForget) {
  pmf::v1::FaceIdentity ada;
  ASSERT_TRUE(Learn(LeftWomanAlone(photo_), "Ada", &ada).ok());
  pmf::v1::RenameFaceRequest rename;
  rename.set_identity_id(ada.identity_id());
  rename.set_name("Ada Lovelace");
  pmf::v1::FaceIdentity renamed;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->RenameFace(&context, rename, &renamed).ok());
  }
  EXPECT_EQ(renamed.name(), "Ada Lovelace");
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id(ada.identity_id());
  pmf::v1::ForgetFaceResponse forgot;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->ForgetFace(&context, forget, &forgot).ok());
  }
  EXPECT_EQ(forgot.removed_embeddings(), renamed.num_embeddings());
  EXPECT_TRUE(ListFaces().empty());
  {
    grpc::ClientContext context;
    EXPECT_EQ(running_.People()->ForgetFace(&context, forget, &forgot).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  // Nothing of her is left on disk: not her id, in the database or its WAL.
  for (const char* file : {"faces.db", "faces.db-wal"}) {
    const std::string bytes = ReadBytes(running_.data_dir / file);
    EXPECT_EQ(bytes.find(ada.identity_id()), std::string::npos) << file;
  }
  // And she is a stranger again.
  const pmf::v1::AnalyzeResponse response = AnalyzeImage(photo_);
  EXPECT_NE(Nearest(response, kLeftNose)->face().name(), "Ada Lovelace");
}

// The console's gallery page shows this thumbnail next to the name.
TEST_F(FacesServerTest, GetFaceThumbnailIsTheLearnedFaceCropUntilForgotten) {
  pmf::v1::FaceIdentity ada;
  ASSERT_TRUE(Learn(LeftWomanAlone(photo_), "Ada", &ada).ok());
  pmf::v1::GetFaceThumbnailRequest request;
  request.set_identity_id(ada.identity_id());
  pmf::v1::FaceThumbnail thumbnail;
  {
    grpc::ClientContext context;
    const grpc::Status status = running_.People()->GetFaceThumbnail(&context, request, &thumbnail);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  EXPECT_EQ(thumbnail.identity_id(), ada.identity_id());
  const std::vector<std::uint8_t> bytes(thumbnail.jpeg().begin(), thumbnail.jpeg().end());
  const cv::Mat crop = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(crop.empty()) << "the thumbnail is a JPEG";
  // dlib's face chip: 150x150 px (face_gallery/gallery.h, kMaxThumbnailBytes).
  EXPECT_EQ(crop.cols, 150);
  EXPECT_EQ(crop.rows, 150);
  EXPECT_GT(thumbnail.seen().seconds(), 0);

  pmf::v1::GetFaceThumbnailRequest nobody;
  nobody.set_identity_id("no-such-identity");
  pmf::v1::GetFaceThumbnailRequest empty;
  for (const auto& [bad, code] : {std::pair{&nobody, grpc::StatusCode::NOT_FOUND},
                                  std::pair{&empty, grpc::StatusCode::INVALID_ARGUMENT}}) {
    grpc::ClientContext context;
    EXPECT_EQ(running_.People()->GetFaceThumbnail(&context, *bad, &thumbnail).error_code(), code);
  }
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id(ada.identity_id());
  pmf::v1::ForgetFaceResponse forgot;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->ForgetFace(&context, forget, &forgot).ok());
  }
  grpc::ClientContext context;
  EXPECT_EQ(running_.People()->GetFaceThumbnail(&context, request, &thumbnail).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(FacesServerTest, SetAutoLearnOffLeavesStrangersUnknown) {
  pmf::v1::SetAutoLearnRequest off;
  off.set_enabled(false);
  pmf::v1::SetAutoLearnResponse now;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->SetAutoLearn(&context, off, &now).ok());
  }
  EXPECT_FALSE(now.enabled());
  const pmf::v1::AnalyzeResponse response = AnalyzeImage(photo_);
  for (const pmf::v1::Person& p : response.people()) {
    EXPECT_TRUE(p.face().identity_id().empty());
    EXPECT_FALSE(p.face().learned_now());
  }
  EXPECT_TRUE(ListFaces().empty());
}

TEST_F(FacesServerTest, ConcurrentAnalyzeAndLearnKeepTheGalleryWhole) {
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  const cv::Mat left = LeftWomanAlone(photo_), middle = MiddleWomanAlone(photo_);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 3; ++i) {
        grpc::Status status;
        if (t % 2 == 0) {
          pmf::v1::FaceIdentity out;
          status = Learn(t == 0 ? left : middle, t == 0 ? "Ada" : "Bea", &out);
        } else {
          pmf::v1::AnalyzeRequest request;
          request.set_image(Jpeg(photo_));
          pmf::v1::AnalyzeResponse response;
          status = Analyze(running_, request, &response);
        }
        // Busy is an answer, not corruption.
        if (!status.ok() && status.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED) ++failures;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
  // Ada and Bea each once (learning twice adds embeddings to the same
  // identity), plus the right woman learned as a stranger.
  std::multiset<std::string> names;
  for (const auto& face : ListFaces()) names.insert(face.name());
  EXPECT_EQ(names.count("Ada"), 1u);
  EXPECT_EQ(names.count("Bea"), 1u);
  EXPECT_LE(names.size(), 3u);
}

// A genuinely different photo of the same man: opencv's basketball1.png and
// basketball2.png are two moments of one scene (640x480, grey). The left man
// faces the camera (nose at (95, 112): tests/pose/labels/photos.txt), the
// right man is in profile. His face is small (eyes ~16 px apart, chip
// sharpness ~5), below the default gate (24 px, 10), so this server lowers
// the gate to what the photo offers; the point here is a second photo, the
// gate has its own tests.
cv::Mat Basketball(int n) {
  return cv::imread(
      (core::DataDir() / "opencv" / ("basketball" + std::to_string(n) + ".png")).string());
}

InProcessServer StartSmallFaceServer() {
  ServerConfig config;
  config.pipeline.face.quality.min_face_px = 12.0f;
  config.pipeline.face.quality.min_sharpness = 2.0;
  auto started = StartServer(config);
  EXPECT_TRUE(started.ok()) << started.status();
  if (!started.ok()) return {};
  EXPECT_TRUE(started->server->pipeline_status().ok()) << started->server->pipeline_status();
  return *std::move(started);
}

const cv::Point2f kBallManNose(95, 112);

TEST(FacesSecondPhotoTest, TheManWithTheBallIsKnownInTheNextPhoto) {
  const cv::Mat first = Basketball(1), second = Basketball(2);
  ASSERT_FALSE(first.empty() || second.empty()) << "run scripts/setup";
  const InProcessServer running = StartSmallFaceServer();
  ASSERT_NE(running.server, nullptr);

  pmf::v1::LearnFaceRequest learn;
  learn.mutable_image()->set_encoded(Jpeg(first(cv::Rect(0, 0, 260, 480)).clone()));
  learn.set_name("Ben");
  pmf::v1::FaceIdentity ben;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    const grpc::Status status = running.People()->LearnFace(&context, learn, &ben);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  pmf::v1::AnalyzeRequest request;
  request.set_image(Jpeg(second));
  pmf::v1::AnalyzeResponse response;
  const grpc::Status status = Analyze(running, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const pmf::v1::Person* left = Nearest(response, kBallManNose);
  ASSERT_NE(left, nullptr);
  ASSERT_TRUE(left->has_face());
  std::cout << "basketball2: Ben at distance " << left->face().distance() << "\n";
  EXPECT_EQ(left->face().identity_id(), ben.identity_id());
  EXPECT_EQ(left->face().name(), "Ben");
  for (const pmf::v1::Person& other : response.people()) {
    if (&other != left) {
      EXPECT_NE(other.face().name(), "Ben");
    }
  }
}

TEST(FacesSecondPhotoTest, TheStrangerWithTheBallKeepsHisIdentity) {
  const cv::Mat first = Basketball(1), second = Basketball(2);
  ASSERT_FALSE(first.empty() || second.empty()) << "run scripts/setup";
  const InProcessServer running = StartSmallFaceServer();
  ASSERT_NE(running.server, nullptr);
  std::string id;
  for (const cv::Mat* photo : {&first, &second}) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(Jpeg(*photo));
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status = Analyze(running, request, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    const pmf::v1::Person* man = Nearest(response, kBallManNose);
    ASSERT_NE(man, nullptr);
    ASSERT_FALSE(man->face().identity_id().empty());
    EXPECT_TRUE(man->face().name().empty());
    if (photo == &first) {
      EXPECT_TRUE(man->face().learned_now());
      id = man->face().identity_id();
    } else {
      EXPECT_FALSE(man->face().learned_now());
      EXPECT_EQ(man->face().identity_id(), id);
    }
  }
}

// The real binary, killed with SIGKILL right after LearnFace answered.
// pmf-server as a child on a free port, data in <dir>/data: its pid and
// port (0 when it wrote none within a minute).
std::pair<pid_t, int> StartServerProcess(const std::filesystem::path& dir) {
  std::filesystem::remove(dir / "port");
  const pid_t pid =
      Spawn(PMF_SERVER_BINARY, {"--listen", "127.0.0.1:0", "--data-dir", (dir / "data").string(),
                                "--port-file=" + (dir / "port").string()});
  const std::optional<int> port = ReadPort(dir / "port", 60s);
  EXPECT_TRUE(port.has_value());
  return std::pair{pid, port.value_or(0)};
}

std::unique_ptr<pmf::v1::PeopleManagement::Stub> StubFor(int port) {
  return pmf::v1::PeopleManagement::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
}

// LearnFace of the left woman of sample1 as "Ada" on the server at `port`,
// waiting for it to be ready (the models may still be loading).
grpc::Status LearnAdaOn(int port, const cv::Mat& sample1, pmf::v1::FaceIdentity* ada) {
  pmf::v1::LearnFaceRequest learn;
  learn.mutable_image()->set_encoded(Jpeg(LeftWomanAlone(sample1)));
  learn.set_name("Ada");
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 120s);
  context.set_wait_for_ready(true);
  return StubFor(port)->LearnFace(&context, learn, ada);
}

TEST(FacesProcessTest, AcknowledgedIdentitiesSurviveSigkill) {
  const cv::Mat photo = Sample1();
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  auto start = [&] { return StartServerProcess(dir); };
  auto [pid, port] = start();
  ASSERT_GT(port, 0);
  pmf::v1::FaceIdentity ada;
  {
    const grpc::Status status = LearnAdaOn(port, photo, &ada);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_TRUE(WaitForExit(pid, 10s).has_value());

  std::tie(pid, port) = start();
  ASSERT_GT(port, 0);
  pmf::v1::ListFacesResponse faces;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    context.set_wait_for_ready(true);
    ASSERT_TRUE(StubFor(port)->ListFaces(&context, {}, &faces).ok());
  }
  ASSERT_EQ(faces.faces_size(), 1);
  EXPECT_EQ(faces.faces(0).identity_id(), ada.identity_id());
  EXPECT_EQ(faces.faces(0).name(), "Ada");
  pmf::v1::AnalyzeRequest analyze;
  analyze.set_image(Jpeg(photo));
  pmf::v1::AnalyzeResponse response;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    ASSERT_TRUE(StubFor(port)->Analyze(&context, analyze, &response).ok());
  }
  const pmf::v1::Person* left = Nearest(response, kLeftNose);
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->face().identity_id(), ada.identity_id());
  kill(pid, SIGTERM);
  WaitForExit(pid, 15s);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing

namespace pmf::server::testing {
namespace {

// Every regular file under `dir`, concatenated: what a disk inspection sees.
std::string AllBytesUnder(const std::filesystem::path& dir) {
  std::string all;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) all += ReadBytes(entry.path());
  }
  return all;
}

unsigned ModeOf(const std::filesystem::path& path) {
  struct stat info {};
  EXPECT_EQ(::stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 0777;
}

int RunToExit(const std::vector<std::string>& args) {
  return WaitForExit(Spawn(PMF_SERVER_BINARY, args), 60s).value_or(-1);
}

TEST(FacesProcessTest, BiometricFilesArePrivateAndWipeLeavesNoTrace) {
  const cv::Mat photo = Sample1();
  ASSERT_FALSE(photo.empty()) << "run scripts/setup";
  const auto dir = FreshDataDir();
  std::filesystem::create_directories(dir);
  const std::filesystem::path data = dir / "data";
  auto [pid, port] = StartServerProcess(dir);
  ASSERT_GT(port, 0);
  pmf::v1::FaceIdentity ada;
  ASSERT_TRUE(LearnAdaOn(port, photo, &ada).ok());
  EXPECT_EQ(ModeOf(data), 0700u);
  EXPECT_EQ(ModeOf(data / "faces.db"), 0600u);
  if (std::filesystem::exists(data / "faces.db-wal")) {
    EXPECT_EQ(ModeOf(data / "faces.db-wal"), 0600u);
  }
  ASSERT_NE(AllBytesUnder(data).find(ada.identity_id()), std::string::npos)
      << "the gallery files hold Ada's id, so the scan below can see one";

  EXPECT_NE(RunToExit({"--wipe", "--yes", "--data-dir", data.string()}), 0)
      << "a wipe under a running server is refused";
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 30s);
    pmf::v1::ListFacesResponse faces;
    ASSERT_TRUE(StubFor(port)->ListFaces(&context, {}, &faces).ok());
    EXPECT_EQ(faces.faces_size(), 1) << "the refused wipe touched nothing";
  }
  kill(pid, SIGTERM);
  ASSERT_TRUE(WaitForExit(pid, 15s).has_value());

  EXPECT_EQ(RunToExit({"--wipe", "--yes", "--data-dir", data.string()}), 0);
  EXPECT_FALSE(std::filesystem::exists(data / "faces.db"));
  EXPECT_FALSE(std::filesystem::exists(data / "faces.db-wal"));
  const std::string left = AllBytesUnder(data);
  EXPECT_EQ(left.find(ada.identity_id()), std::string::npos);
  EXPECT_EQ(left.find("Ada"), std::string::npos);
  EXPECT_EQ(RunToExit({"--wipe", "--yes", "--data-dir", data.string()}), 0)
      << "wiping twice is fine";

  std::tie(pid, port) = StartServerProcess(dir);
  ASSERT_GT(port, 0);
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 60s);
    context.set_wait_for_ready(true);
    pmf::v1::ListFacesResponse faces;
    ASSERT_TRUE(StubFor(port)->ListFaces(&context, {}, &faces).ok());
    EXPECT_EQ(faces.faces_size(), 0) << "a wiped server starts with nobody";
  }
  kill(pid, SIGTERM);
  WaitForExit(pid, 15s);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pmf::server::testing
