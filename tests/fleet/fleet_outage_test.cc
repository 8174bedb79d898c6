// Two real pmf-servers (in process, real pose and dlib models) sharing one
// real PostgreSQL, the database stopped under load and started again (issue
// 22, acceptance 2; docs/fleet.md's fault table):
// - Analyze never fails, on either server, before, during or after the
//   outage, and keeps naming the person learned before it;
// - during it, LearnFace/RenameFace/ForgetFace/SetAutoLearn answer
//   UNAVAILABLE naming the store, and health's pmf.store is NOT_SERVING
//   while pmf.v1.PeopleManagement stays SERVING (Analyze works);
// - after it, everything recovers by itself: pmf.store SERVING again, writes
//   succeed, what one server learns the other recognises, and every write
//   acknowledged before the outage is still there.
//
// Photo: face-api sample1.jpg, three women at a bar (tests/server/sample1.h);
// the left one is learned as "Ada" from a crop of her alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "../face_gallery/test_faces.h"
#include "../face_gallery/test_stores.h"
#include "postgres_server.h"
#include "tests/server/sample1.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using Clock = std::chrono::steady_clock;
using Health = grpc::health::v1::HealthCheckResponse;

const cv::Point2f kLeftNose(460, 501);

// [s] How long the servers get to notice a change of the database's state:
// the follower retries every 250 ms and reconnects at most every 500 ms.
constexpr int kNoticeWithinS = 5;

// The name Analyze gives the left woman of the whole photo ("" for none).
std::string NameOfLeft(const pmf::v1::AnalyzeResponse& response) {
  const pmf::v1::Person* best = nullptr;
  double best_d = 1e18;
  for (const pmf::v1::Person& p : response.people()) {
    const double d = std::hypot(p.keypoints(0).x() - kLeftNose.x, p.keypoints(0).y() - kLeftNose.y);
    if (d < best_d) {
      best_d = d;
      best = &p;
    }
  }
  return best != nullptr && best->has_face() ? best->face().name() : std::string();
}

class FleetOutageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = Sample1();
    ASSERT_FALSE(photo_.empty()) << "run scripts/setup";
    ASSERT_NE(face_gallery::testing::SharedPostgres(), nullptr);
    ServerConfig config = RealPhotoConfig();
    config.store.url =
        face_gallery::testing::PostgresUrlFor(face_gallery::testing::FreshDir("outage") / "db");
    for (InProcessServer* running : {&a_, &b_}) {
      auto started = StartRealModelServer({}, config);
      ASSERT_TRUE(started.ok()) << started.status();
      *running = *std::move(started);
    }
  }

  void TearDown() override {
    // A failed assertion during the outage must not leave the database down
    // for the next test of this process.
    store::testing::PostgresServer* postgres = face_gallery::testing::SharedPostgres();
    if (postgres != nullptr && !postgres->running()) (void)postgres->Restart();
  }

  grpc::Status Learn(const InProcessServer& on, const cv::Mat& image, const std::string& name,
                     pmf::v1::FaceIdentity* out) {
    pmf::v1::LearnFaceRequest request;
    request.mutable_image()->set_encoded(JpegOf(image, 92));
    request.set_name(name);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    return on.People()->LearnFace(&context, request, out);
  }

  static bool WaitForHealth(const InProcessServer& on, const std::string& service,
                            Health::ServingStatus wanted) {
    const auto until = Clock::now() + std::chrono::seconds(kNoticeWithinS);
    while (Clock::now() < until) {
      grpc::Status status;
      if (HealthOf(on, service, &status) == wanted && status.ok()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  cv::Mat photo_;
  InProcessServer a_;
  InProcessServer b_;
};

// Analyze of the whole photo on both servers in a loop, counting what failed
// and what did not name Ada.
class AnalyzeLoad {
 public:
  AnalyzeLoad(const InProcessServer& a, const InProcessServer& b, const cv::Mat& photo) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(JpegOf(photo, 92));
    for (const InProcessServer* server : {&a, &b}) {
      threads_.emplace_back([this, server, request] {
        while (!stop_.load()) {
          pmf::v1::AnalyzeResponse response;
          const grpc::Status status = Analyze(*server, request, &response);
          ++calls_;
          if (!status.ok()) {
            ++failed_;
            std::fprintf(stderr, "Analyze failed: %d %s\n", status.error_code(),
                         status.error_message().c_str());
          } else if (NameOfLeft(response) != "Ada") {
            ++unnamed_;
          }
        }
      });
    }
  }
  ~AnalyzeLoad() { Stop(); }
  void Stop() {
    stop_ = true;
    for (std::thread& thread : threads_) {
      if (thread.joinable()) thread.join();
    }
  }
  int calls() const { return calls_; }
  int failed() const { return failed_; }
  int unnamed() const { return unnamed_; }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int> calls_{0};
  std::atomic<int> failed_{0};
  std::atomic<int> unnamed_{0};
  std::vector<std::thread> threads_;
};

TEST_F(FleetOutageTest, AnalyzeNeverFailsWritesAreUnavailableAndAllRecovers) {
  // Before: Ada learned on a, recognised on b.
  pmf::v1::FaceIdentity ada;
  grpc::Status learned = Learn(a_, LeftWomanAlone(photo_), "Ada", &ada);
  ASSERT_TRUE(learned.ok()) << learned.error_message();
  pmf::v1::AnalyzeRequest whole;
  whole.set_image(JpegOf(photo_, 92));
  const auto until = Clock::now() + std::chrono::seconds(kNoticeWithinS);
  std::string on_b;
  while (on_b != "Ada" && Clock::now() < until) {
    pmf::v1::AnalyzeResponse response;
    ASSERT_TRUE(Analyze(b_, whole, &response).ok());
    on_b = NameOfLeft(response);
  }
  ASSERT_EQ(on_b, "Ada") << "b never recognised what a learned";
  ASSERT_TRUE(WaitForHealth(a_, "pmf.store", Health::SERVING));

  AnalyzeLoad load(a_, b_, photo_);
  std::this_thread::sleep_for(std::chrono::seconds(1));

  // The outage.
  store::testing::PostgresServer& postgres = *face_gallery::testing::SharedPostgres();
  ASSERT_TRUE(postgres.Stop().ok());
  const int calls_at_stop = load.calls();
  pmf::v1::FaceIdentity middle;
  const grpc::Status learn_down = Learn(b_, MiddleWomanAlone(photo_), "Bea", &middle);
  pmf::v1::RenameFaceRequest rename;
  rename.set_identity_id(ada.identity_id());
  rename.set_name("Ada L.");
  pmf::v1::FaceIdentity renamed;
  grpc::ClientContext rename_context;
  const grpc::Status rename_down = a_.People()->RenameFace(&rename_context, rename, &renamed);
  pmf::v1::ForgetFaceRequest forget;
  forget.set_identity_id(ada.identity_id());
  pmf::v1::ForgetFaceResponse forgotten;
  grpc::ClientContext forget_context;
  const grpc::Status forget_down = b_.People()->ForgetFace(&forget_context, forget, &forgotten);
  const bool store_down_a = WaitForHealth(a_, "pmf.store", Health::NOT_SERVING);
  const bool store_down_b = WaitForHealth(b_, "pmf.store", Health::NOT_SERVING);
  const bool people_up = WaitForHealth(a_, "pmf.v1.PeopleManagement", Health::SERVING);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const int calls_during = load.calls() - calls_at_stop;
  const core::Status restarted = postgres.Restart();
  ASSERT_TRUE(restarted.ok()) << restarted;

  EXPECT_EQ(learn_down.error_code(), grpc::StatusCode::UNAVAILABLE) << learn_down.error_message();
  // The store's description (its conninfo without a password) and why.
  EXPECT_NE(learn_down.error_message().find("face gallery database host=127.0.0.1"),
            std::string::npos)
      << "the error names the store: " << learn_down.error_message();
  EXPECT_EQ(rename_down.error_code(), grpc::StatusCode::UNAVAILABLE) << rename_down.error_message();
  EXPECT_EQ(forget_down.error_code(), grpc::StatusCode::UNAVAILABLE) << forget_down.error_message();
  EXPECT_TRUE(store_down_a);
  EXPECT_TRUE(store_down_b);
  EXPECT_TRUE(people_up);
  EXPECT_GT(calls_during, 0) << "no Analyze ran during the outage";

  // After: recovered by itself.
  EXPECT_TRUE(WaitForHealth(a_, "pmf.store", Health::SERVING));
  EXPECT_TRUE(WaitForHealth(b_, "pmf.store", Health::SERVING));
  pmf::v1::FaceIdentity bea;
  learned = Learn(b_, MiddleWomanAlone(photo_), "Bea", &bea);
  EXPECT_TRUE(learned.ok()) << learned.error_message();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  load.Stop();
  std::printf(
      "Analyze calls: %d (%d during the %s outage), failed %d, left woman not named Ada %d\n",
      load.calls(), calls_during, "database", load.failed(), load.unnamed());
  EXPECT_EQ(load.failed(), 0);
  EXPECT_EQ(load.unnamed(), 0);

  // Nothing acknowledged lost, and both servers agree.
  for (const InProcessServer* server : {&a_, &b_}) {
    bool both = false;
    const auto listed_until = Clock::now() + std::chrono::seconds(kNoticeWithinS);
    std::vector<std::string> names;
    while (!both && Clock::now() < listed_until) {
      pmf::v1::ListFacesResponse list;
      grpc::ClientContext context;
      ASSERT_TRUE(server->People()->ListFaces(&context, {}, &list).ok());
      names.clear();
      for (const pmf::v1::FaceIdentity& face : list.faces()) {
        if (!face.name().empty()) names.push_back(face.name());
      }
      std::sort(names.begin(), names.end());
      both = names == std::vector<std::string>{"Ada", "Bea"};
      if (!both) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_TRUE(both) << "named faces on a server: " << names.size();
  }
}

}  // namespace
}  // namespace pmf::server::testing
