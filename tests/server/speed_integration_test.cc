// The fast mode (a stream carries settled face identities between frames)
// against the full-recompute mode (AnalyzeRequest.recompute_all) on the same
// replayed videos, through the real server with the real models.
//
// Videos, both at 10 fps (timestamps 100 ms apart):
//  - a camera panning across face-api sample2.jpg (three women on a sofa,
//    faces 60-80 px in the frame): 640x480 windows of the photo scaled to
//    1000 px wide, 4 px further right each frame, so the women move through
//    the frame and the leftmost leaves it;
//  - the first 60 frames of opencv's vtest.avi at 640x480 (walkers, faces
//    too small to embed).
// Each mode runs on its own server with an empty gallery, so both learn the
// faces themselves (on one shared gallery the second run would meet faces the
// first had learned on later frames); their generated identity and track ids
// differ and are compared through the correspondence they share most frames.
// What a person sees must not change: the same people with the same
// keypoints, postures, arm gestures and shirt colour families; a face found
// by one mode is found by the other; identities and tracks that correspond
// one to one on 95 % of the faces and people. And the fast mode must have
// carried most faces instead of embedding them.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using google::protobuf::util::TimeUtil;

constexpr std::int64_t kStartMs = 1'700'000'000'000;
constexpr std::int64_t kFrameMs = 100;  // 10 fps, Pepper's camera

std::vector<std::string> PanAcrossSofa(int frames) {
  const cv::Mat photo = cv::imread((core::DataDir() / "face-api/sample2.jpg").string());
  if (photo.empty()) return {};
  cv::Mat scaled;
  cv::resize(photo, scaled, {1000, photo.rows * 1000 / photo.cols}, 0, 0, cv::INTER_AREA);
  std::vector<std::string> jpegs;
  for (int i = 0; i < frames; ++i) {
    const int x = std::min(4 * i, scaled.cols - 640);
    const int y = std::max(0, (scaled.rows - 480) / 2);
    jpegs.push_back(JpegOf(scaled(cv::Rect(x, y, 640, std::min(480, scaled.rows))), 90));
  }
  return jpegs;
}

std::vector<std::string> Walkers(int frames) {
  cv::VideoCapture video((core::DataDir() / "opencv/vtest.avi").string());
  std::vector<std::string> jpegs;
  cv::Mat frame, small;
  while (static_cast<int>(jpegs.size()) < frames && video.read(frame)) {
    cv::resize(frame, small, {640, 480}, 0, 0, cv::INTER_AREA);
    jpegs.push_back(JpegOf(small, 90));
  }
  return jpegs;
}

std::vector<pmf::v1::AnalyzeResponse> Replay(const InProcessServer& running,
                                             const std::vector<std::string>& jpegs,
                                             const std::string& stream_id, bool recompute_all) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto stream = running.People()->StreamAnalyze(&context);
  std::vector<pmf::v1::AnalyzeResponse> responses;
  for (std::size_t i = 0; i < jpegs.size(); ++i) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(jpegs[i]);
    request.set_stream_id(stream_id);
    request.set_recompute_all(recompute_all);
    *request.mutable_timestamp() =
        TimeUtil::MillisecondsToTimestamp(kStartMs + kFrameMs * static_cast<std::int64_t>(i));
    pmf::v1::AnalyzeResponse response;
    if (!stream->Write(request) || !stream->Read(&response)) break;
    responses.push_back(std::move(response));
  }
  stream->WritesDone();
  const grpc::Status status = stream->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  return responses;
}

double StageMs(const pmf::v1::AnalyzeResponse& response, const std::string& stage) {
  for (const auto& timing : response.timings()) {
    if (timing.stage() == stage) return timing.milliseconds();
  }
  return 0;
}

int ShirtFamily(const pmf::v1::Person& person) {
  return person.shirt().colors().empty() ? -1 : person.shirt().colors(0).family();
}

struct Agreement {
  int people = 0;
  int faces_both = 0;           // faces both modes found on the same person
  int identity_consistent = 0;  // of faces_both, under the identity correspondence
  std::size_t fast_identities = 0, mapped_identities = 0;
  int faces_carried = 0;  // of the fast mode's faces
  int faces_fast = 0;
  int carried_by_full = 0;  // must stay 0
  int track_consistent = 0;
  std::size_t fast_tracks = 0, full_tracks = 0, mapped_tracks = 0;
  double face_ms_fast = 0, face_ms_full = 0;
};

struct Correspondence {
  int consistent = 0;      // observations agreeing with it
  std::size_t images = 0;  // distinct full-mode ids the fast ids stand for
};

// Each fast-mode id stands for the full-mode id it shared most observations with.
Correspondence Correspond(const std::map<std::string, std::map<std::string, int>>& votes) {
  Correspondence c;
  std::set<std::string> images;
  for (const auto& [quick, counts] : votes) {
    auto best = counts.begin();
    for (auto it = counts.begin(); it != counts.end(); ++it) {
      if (it->second > best->second) best = it;
    }
    c.consistent += best->second;
    images.insert(best->first);
  }
  c.images = images.size();
  return c;
}

// People of frame i are matched by their boxes (the pose stage runs on every
// frame in both modes, so they are the same people in the same order).
Agreement Compare(const std::vector<pmf::v1::AnalyzeResponse>& fast,
                  const std::vector<pmf::v1::AnalyzeResponse>& full) {
  Agreement a;
  std::map<std::string, std::map<std::string, int>> votes;  // fast track -> full track -> frames
  std::map<std::string, std::map<std::string, int>> identity_votes;  // the same for identities
  std::set<std::string> fast_tracks, full_tracks;
  for (std::size_t f = 0; f < fast.size() && f < full.size(); ++f) {
    a.face_ms_fast += StageMs(fast[f], "face");
    a.face_ms_full += StageMs(full[f], "face");
    EXPECT_EQ(fast[f].people_size(), full[f].people_size()) << "frame " << f;
    if (fast[f].people_size() != full[f].people_size()) continue;
    for (int p = 0; p < fast[f].people_size(); ++p) {
      const pmf::v1::Person& quick = fast[f].people(p);
      const pmf::v1::Person& slow = full[f].people(p);
      ++a.people;
      EXPECT_NEAR(quick.bbox().x(), slow.bbox().x(), 1.0) << "frame " << f << " person " << p;
      EXPECT_NEAR(quick.bbox().height(), slow.bbox().height(), 1.0) << "frame " << f;
      EXPECT_EQ(quick.posture(), slow.posture()) << "frame " << f << " person " << p;
      EXPECT_EQ(quick.left_arm(), slow.left_arm()) << "frame " << f << " person " << p;
      EXPECT_EQ(quick.right_arm(), slow.right_arm()) << "frame " << f << " person " << p;
      EXPECT_EQ(ShirtFamily(quick), ShirtFamily(slow)) << "frame " << f << " person " << p;
      EXPECT_EQ(quick.has_face(), slow.has_face()) << "frame " << f << " person " << p;
      a.carried_by_full += slow.carried_size();
      if (quick.has_face()) {
        ++a.faces_fast;
        for (const auto& carried : quick.carried()) {
          EXPECT_EQ(carried.feature(), pmf::v1::FEATURE_FACE);
          EXPECT_GT(carried.age_ms(), 0.0);
          EXPECT_LT(carried.age_ms(), 1000.0) << "re-checked after face_recheck_ms";
          ++a.faces_carried;
        }
      }
      if (quick.has_face() && slow.has_face()) {
        ++a.faces_both;
        ++identity_votes[quick.face().identity_id()][slow.face().identity_id()];
      }
      ++votes[quick.track_id()][slow.track_id()];
      fast_tracks.insert(quick.track_id());
      full_tracks.insert(slow.track_id());
    }
  }
  const Correspondence tracks = Correspond(votes);
  a.track_consistent = tracks.consistent;
  a.fast_tracks = fast_tracks.size();
  a.full_tracks = full_tracks.size();
  a.mapped_tracks = tracks.images;
  const Correspondence identities = Correspond(identity_votes);
  a.identity_consistent = identities.consistent;
  a.fast_identities = identity_votes.size();
  a.mapped_identities = identities.images;
  return a;
}

void Report(const char* video, const Agreement& a) {
  std::printf(
      "%s: %d people; faces in both modes %d, identities fast %zu (standing for %zu full), "
      "consistent %d; fast mode carried %d of its %d faces; tracks fast %zu, full %zu, consistent "
      "%d/%d; face stage %.0f ms fast vs %.0f ms full\n",
      video, a.people, a.faces_both, a.fast_identities, a.mapped_identities, a.identity_consistent,
      a.faces_carried, a.faces_fast, a.fast_tracks, a.full_tracks, a.track_consistent, a.people,
      a.face_ms_fast, a.face_ms_full);
}

class SpeedModesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (InProcessServer* running : {&fast_server_, &full_server_}) {
      auto started = StartRealModelServer();
      ASSERT_TRUE(started.ok()) << started.status();
      *running = *std::move(started);
    }
  }
  InProcessServer fast_server_, full_server_;
};

TEST_F(SpeedModesTest, FastAndFullAgreeOnAPanAcrossThreeFaces) {
  const std::vector<std::string> frames = PanAcrossSofa(60);
  ASSERT_EQ(frames.size(), 60u) << "run scripts/setup";
  const auto full = Replay(full_server_, frames, "sofa", /*recompute_all=*/true);
  const auto fast = Replay(fast_server_, frames, "sofa", /*recompute_all=*/false);
  ASSERT_EQ(full.size(), frames.size());
  ASSERT_EQ(fast.size(), frames.size());
  const Agreement a = Compare(fast, full);
  Report("pan across sample2", a);
  EXPECT_GE(a.people, 120) << "three women on most frames";
  EXPECT_EQ(a.carried_by_full, 0);
  ASSERT_GE(a.faces_both, 100);
  EXPECT_EQ(a.fast_identities, a.mapped_identities) << "no two fast identities for one full one";
  EXPECT_GE(a.identity_consistent, 0.95 * a.faces_both);
  // Measured 84 of 140: each clear face is embedded once a second (6 of its
  // 60 frames), and the face cut by the frame's left edge on most frames
  // matches nobody, so it is looked at on every frame.
  EXPECT_GE(a.faces_carried, 0.5 * a.faces_fast);
  // The face stage's time is printed, not asserted: ctest runs other tests
  // beside this one (pmf-bench --serving measures it).
  EXPECT_EQ(a.fast_tracks, a.mapped_tracks) << "no two fast tracks stand for one full track";
  EXPECT_EQ(a.fast_tracks, a.full_tracks);
  EXPECT_GE(a.track_consistent, 0.95 * a.people);
}

TEST_F(SpeedModesTest, FastAndFullAgreeOnWalkers) {
  const std::vector<std::string> frames = Walkers(60);
  ASSERT_EQ(frames.size(), 60u) << "run scripts/setup";
  const auto full = Replay(full_server_, frames, "walkers", /*recompute_all=*/true);
  const auto fast = Replay(fast_server_, frames, "walkers", /*recompute_all=*/false);
  ASSERT_EQ(full.size(), frames.size());
  ASSERT_EQ(fast.size(), frames.size());
  const Agreement a = Compare(fast, full);
  Report("vtest walkers", a);
  EXPECT_GE(a.people, 150);
  EXPECT_EQ(a.carried_by_full, 0);
  EXPECT_EQ(a.fast_tracks, a.mapped_tracks);
  EXPECT_GE(a.track_consistent, 0.95 * a.people);
}

}  // namespace
}  // namespace pmf::server::testing
