// The fast mode (a stream carries settled face identities, "unknown" for faces
// too small to learn, a small person's second look between frames, and the
// far-people tiles' walkers on every other frame)
// against the full-recompute mode (AnalyzeRequest.recompute_all) on the same
// replayed videos, through the real server with the real models.
//
// Videos, both at 10 fps (timestamps 100 ms apart):
//  - a camera panning across face-api sample2.jpg (three women on a sofa,
//    faces 60-80 px in the frame): 640x480 windows of the photo scaled to
//    1000 px wide, 4 px further right each frame, so the women move through
//    the frame and the leftmost leaves it;
//  - the first 60 frames of opencv's vtest.avi at 640x480 (walkers, faces
//    too small to learn).
// Each mode runs on its own server with an empty gallery, so both learn the
// faces themselves (on one shared gallery the second run would meet faces the
// first had learned on later frames); their generated identity and track ids
// differ and are compared through the correspondence they share most frames.
// What a person sees must not change where nothing is carried: the same
// people with the same keypoints, postures, arm gestures and shirt colour
// families; a face found by one mode is found by the other; identities that
// correspond one to one on 95 % of the faces. A carried second look (its
// keypoints moved with the person, its posture) is counted against the full
// mode's at a stated rate. Tracks correspond on 95 % of the people on the pan;
// on the walkers at a stated rate (see there). And the fast mode must really
// skip: carried faces and looks, less face and second-look time.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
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

// Replay, and the wall time it took into `wall_ms`.
std::vector<pmf::v1::AnalyzeResponse> TimedReplay(const InProcessServer& running,
                                                  const std::vector<std::string>& jpegs,
                                                  const std::string& stream_id, bool recompute_all,
                                                  double* wall_ms) {
  const auto start = std::chrono::steady_clock::now();
  auto responses = Replay(running, jpegs, stream_id, recompute_all);
  *wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return responses;
}

double StageMs(const pmf::v1::AnalyzeResponse& response, const std::string& stage) {
  for (const auto& timing : response.timings()) {
    if (timing.stage() == stage) return timing.milliseconds();
  }
  return 0;
}

// [ms] A stage's time over the frames, without those over 100 ms: a server's
// first face embeddings of a batch size pay for setting up (about 450 ms, on
// two frames of each mode's replay here), in whichever mode meets them first.
double SumOfUsualFrames(const std::vector<pmf::v1::AnalyzeResponse>& responses,
                        const std::string& stage) {
  constexpr double kSetUpMs = 100;
  double sum = 0;
  for (const auto& response : responses) {
    const double ms = StageMs(response, stage);
    if (ms < kSetUpMs) sum += ms;
  }
  return sum;
}

int ShirtFamily(const pmf::v1::Person& person) {
  return person.shirt().colors().empty() ? -1 : person.shirt().colors(0).family();
}

struct Agreement {
  int people = 0;
  int faces_both = 0;           // faces both modes found on the same person
  int identity_consistent = 0;  // of faces_both, under the identity correspondence
  std::size_t fast_identities = 0, mapped_identities = 0;
  int faces_carried = 0;          // of the fast mode's faces
  int unknown_faces_carried = 0;  // of those, carried as "matched nobody"
  int faces_fast = 0;
  int faces_full = 0;       // the full mode embeds every one of its faces
  int carried_by_full = 0;  // must stay 0
  // People whose second look the fast mode skipped (FEATURE_KEYPOINTS and
  // FEATURE_POSTURE carried), and on how many of them the carried posture and
  // the arm gestures and shirt family from the whole-frame keypoints were the
  // full mode's.
  int looks_carried = 0;
  int carried_posture_agrees = 0;
  int gestures_agree_when_carried = 0;
  int shirt_agrees_when_carried = 0;
  int face_found_agrees_when_carried = 0;  // a face box from the look's moved head keypoints
  int track_consistent = 0;
  std::size_t fast_tracks = 0, full_tracks = 0, mapped_tracks = 0;
  // The same from the full mode's side: each full track stands for the fast
  // track it shared most people with.
  int track_consistent_from_full = 0;
  std::size_t mapped_tracks_from_full = 0;
  double face_ms_fast = 0, face_ms_full = 0;
  double second_look_ms_fast = 0, second_look_ms_full = 0;
  int frames_look_skipped = 0;  // fast-mode frames whose small people all carried their look
  // Frames where the modes saw a different number of people (left out of the
  // per-person comparison), and the people the fast mode had fewer / more
  // there: the far-people tiles run on every other frame of a stream
  // (reuse.far_people_every_frames), so a far walker the tiles would have
  // found first on a frame between is found one frame later.
  int frames_people_differ = 0;
  int people_fewer = 0, people_more = 0;
  double wall_ms_fast = 0, wall_ms_full = 0;
};

bool Carries(const pmf::v1::Person& person, pmf::v1::Feature feature) {
  for (const auto& carried : person.carried()) {
    if (carried.feature() == feature) return true;
  }
  return false;
}

// Every keypoint of the two people within 1 px.
void ExpectSameKeypoints(const pmf::v1::Person& quick, const pmf::v1::Person& slow,
                         std::size_t frame, int person) {
  ASSERT_EQ(quick.keypoints_size(), slow.keypoints_size());
  for (int k = 0; k < quick.keypoints_size(); ++k) {
    EXPECT_NEAR(quick.keypoints(k).x(), slow.keypoints(k).x(), 1.0)
        << "frame " << frame << " person " << person << " keypoint " << k;
    EXPECT_NEAR(quick.keypoints(k).y(), slow.keypoints(k).y(), 1.0)
        << "frame " << frame << " person " << person << " keypoint " << k;
  }
  EXPECT_NEAR(quick.bbox().x(), slow.bbox().x(), 1.0) << "frame " << frame << " person " << person;
  EXPECT_NEAR(quick.bbox().height(), slow.bbox().height(), 1.0) << "frame " << frame;
}

// What the fast mode says it carried: each entry younger than its re-check
// (face_recheck_ms, unknown_face_recheck_ms: 1 s; a second look: every 5th
// frame, 500 ms at 10 fps), a look carried as keypoints and posture together.
void CountCarried(const pmf::v1::Person& quick, const pmf::v1::Person& slow, Agreement& a) {
  for (const auto& carried : quick.carried()) {
    EXPECT_GT(carried.age_ms(), 0.0);
    EXPECT_LT(carried.age_ms(), 1000.0) << "re-checked after its recheck time";
    if (carried.feature() == pmf::v1::FEATURE_FACE) {
      ++a.faces_carried;
      if (quick.face().identity_id().empty()) ++a.unknown_faces_carried;
    } else if (carried.feature() == pmf::v1::FEATURE_KEYPOINTS) {
      EXPECT_LT(carried.age_ms(), 500.0) << "a second look every 5 frames";
      EXPECT_TRUE(Carries(quick, pmf::v1::FEATURE_POSTURE)) << "the posture is the look's";
      ++a.looks_carried;
      a.carried_posture_agrees += quick.posture() == slow.posture() ? 1 : 0;
      a.gestures_agree_when_carried +=
          quick.left_arm() == slow.left_arm() && quick.right_arm() == slow.right_arm() ? 1 : 0;
      a.shirt_agrees_when_carried += ShirtFamily(quick) == ShirtFamily(slow) ? 1 : 0;
      a.face_found_agrees_when_carried += quick.has_face() == slow.has_face() ? 1 : 0;
    } else {
      EXPECT_EQ(carried.feature(), pmf::v1::FEATURE_POSTURE) << "nothing else is carried";
    }
  }
}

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
  std::map<std::string, std::map<std::string, int>> votes_from_full;  // full -> fast -> frames
  std::map<std::string, std::map<std::string, int>> identity_votes;   // the same for identities
  std::set<std::string> fast_tracks, full_tracks;
  for (std::size_t f = 0; f < fast.size() && f < full.size(); ++f) {
    for (const pmf::v1::Person& person : fast[f].people()) {
      if (Carries(person, pmf::v1::FEATURE_KEYPOINTS)) {
        ++a.frames_look_skipped;
        break;
      }
    }
    if (fast[f].people_size() != full[f].people_size()) {
      ++a.frames_people_differ;
      a.people_fewer += std::max(0, full[f].people_size() - fast[f].people_size());
      a.people_more += std::max(0, fast[f].people_size() - full[f].people_size());
      continue;
    }
    for (int p = 0; p < fast[f].people_size(); ++p) {
      const pmf::v1::Person& quick = fast[f].people(p);
      const pmf::v1::Person& slow = full[f].people(p);
      ++a.people;
      // A skipped second look leaves the whole-frame keypoints (and what
      // comes from them) where the full mode has the look's: counted, not
      // asserted equal (CountCarried).
      if (!Carries(quick, pmf::v1::FEATURE_KEYPOINTS)) {
        ExpectSameKeypoints(quick, slow, f, p);
        EXPECT_EQ(quick.posture(), slow.posture()) << "frame " << f << " person " << p;
        EXPECT_EQ(quick.left_arm(), slow.left_arm()) << "frame " << f << " person " << p;
        EXPECT_EQ(quick.right_arm(), slow.right_arm()) << "frame " << f << " person " << p;
        EXPECT_EQ(ShirtFamily(quick), ShirtFamily(slow)) << "frame " << f << " person " << p;
        EXPECT_EQ(quick.has_face(), slow.has_face()) << "frame " << f << " person " << p;
      }
      a.carried_by_full += slow.carried_size();
      if (quick.has_face()) ++a.faces_fast;
      if (slow.has_face()) ++a.faces_full;
      CountCarried(quick, slow, a);
      if (quick.has_face() && slow.has_face()) {
        ++a.faces_both;
        ++identity_votes[quick.face().identity_id()][slow.face().identity_id()];
      }
      ++votes[quick.track_id()][slow.track_id()];
      ++votes_from_full[slow.track_id()][quick.track_id()];
      fast_tracks.insert(quick.track_id());
      full_tracks.insert(slow.track_id());
    }
  }
  a.face_ms_fast = SumOfUsualFrames(fast, "face");
  a.face_ms_full = SumOfUsualFrames(full, "face");
  a.second_look_ms_fast = SumOfUsualFrames(fast, "pose_small_people");
  a.second_look_ms_full = SumOfUsualFrames(full, "pose_small_people");
  const Correspondence tracks = Correspond(votes);
  const Correspondence from_full = Correspond(votes_from_full);
  a.track_consistent_from_full = from_full.consistent;
  a.mapped_tracks_from_full = from_full.images;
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
      "consistent %d; fast mode carried %d of its %d faces (%d unknown); second looks carried "
      "%d on %d frames (posture agrees %d, gestures %d, shirt family %d, face found %d); tracks "
      "fast %zu, full %zu, consistent %d/%d (from the full side %d, %zu full tracks standing for "
      "%zu fast); face stage %.0f ms fast vs %.0f ms full; second look %.0f ms fast vs %.0f ms "
      "full (frames over 100 ms left out); replay %.0f ms fast vs %.0f ms full; people counts "
      "differ on %d frames (fast %d fewer, %d more)\n",
      video, a.people, a.faces_both, a.fast_identities, a.mapped_identities, a.identity_consistent,
      a.faces_carried, a.faces_fast, a.unknown_faces_carried, a.looks_carried,
      a.frames_look_skipped, a.carried_posture_agrees, a.gestures_agree_when_carried,
      a.shirt_agrees_when_carried, a.face_found_agrees_when_carried, a.fast_tracks, a.full_tracks,
      a.track_consistent, a.people, a.track_consistent_from_full, a.full_tracks,
      a.mapped_tracks_from_full, a.face_ms_fast, a.face_ms_full, a.second_look_ms_fast,
      a.second_look_ms_full, a.wall_ms_fast, a.wall_ms_full, a.frames_people_differ, a.people_fewer,
      a.people_more);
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
  double full_ms = 0, fast_ms = 0;
  const auto full = TimedReplay(full_server_, frames, "sofa", /*recompute_all=*/true, &full_ms);
  const auto fast = TimedReplay(fast_server_, frames, "sofa", /*recompute_all=*/false, &fast_ms);
  ASSERT_EQ(full.size(), frames.size());
  ASSERT_EQ(fast.size(), frames.size());
  Agreement a = Compare(fast, full);
  a.wall_ms_fast = fast_ms;
  a.wall_ms_full = full_ms;
  Report("pan across sample2", a);
  EXPECT_GE(a.people, 120) << "three women on most frames";
  EXPECT_EQ(a.frames_people_differ, 0) << "no far people on a sofa";
  EXPECT_EQ(a.carried_by_full, 0);
  ASSERT_GE(a.faces_both, 100);
  EXPECT_EQ(a.fast_identities, a.mapped_identities) << "no two fast identities for one full one";
  EXPECT_GE(a.identity_consistent, 0.95 * a.faces_both);
  // Measured 107 of 140 (30 of them "unknown": a face too small or cut by
  // the frame's edge, carried while it stays so); each clear face is embedded
  // once a second (6 of its 60 frames). 77 of 140 before unknown faces were
  // carried.
  EXPECT_GE(a.faces_carried, 0.65 * a.faces_fast);
  EXPECT_GE(a.unknown_faces_carried, 10);
  // The fast mode really skips: measured 252 ms against 1159 ms (frames of
  // set-up left out; load average 5-7; pmf-bench --serving measures it).
  EXPECT_LT(a.face_ms_fast, a.face_ms_full);
  EXPECT_EQ(a.fast_tracks, a.mapped_tracks) << "no two fast tracks stand for one full track";
  EXPECT_EQ(a.fast_tracks, a.full_tracks);
  EXPECT_GE(a.track_consistent, 0.95 * a.people);
}

TEST_F(SpeedModesTest, FastAndFullAgreeOnWalkers) {
  const std::vector<std::string> frames = Walkers(60);
  ASSERT_EQ(frames.size(), 60u) << "run scripts/setup";
  double full_ms = 0, fast_ms = 0;
  const auto full = TimedReplay(full_server_, frames, "walkers", /*recompute_all=*/true, &full_ms);
  const auto fast = TimedReplay(fast_server_, frames, "walkers", /*recompute_all=*/false, &fast_ms);
  ASSERT_EQ(full.size(), frames.size());
  ASSERT_EQ(fast.size(), frames.size());
  Agreement a = Compare(fast, full);
  a.wall_ms_fast = fast_ms;
  a.wall_ms_full = full_ms;
  Report("vtest walkers", a);
  EXPECT_GE(a.people, 150);
  // The tiles run on every other frame: measured 11 of 60 frames with
  // another count (fast 6 people fewer, 5 more: a far walker the tiles find
  // on one frame and miss on the next is carried one frame, or found a
  // frame late). Stated: at most a quarter of the frames, and at most one
  // person off on each of them on average.
  EXPECT_LE(a.frames_people_differ, 15);
  EXPECT_LE(a.people_fewer + a.people_more, a.frames_people_differ + 2);
  EXPECT_EQ(a.carried_by_full, 0);
  // Faces too small to learn (eyes under 18 px) are carried as "unknown":
  // measured 15 of 28, the face stage 0.02 ms a frame against 6.2 ms
  // (pmf-bench --serving, median). The fast mode embeds fewer faces: counted,
  // not timed (a walker's face stage is a few ms a frame, so a neighbour's
  // load flipped the sums in a fresh-clone CI run: 291 ms fast against 165).
  EXPECT_GE(a.unknown_faces_carried, 0.3 * a.faces_fast);
  EXPECT_LT(a.faces_fast - a.faces_carried, a.faces_full);
  // The second look is skipped on some frames (measured 19 of 60: vtest's
  // walkers cross each other, and a person whose box continues none clearly
  // is new and needs a look), and its carried posture is the full mode's
  // (measured 55 of 55; gestures 54, shirt family 54 from the look's moved
  // keypoints).
  EXPECT_GE(a.frames_look_skipped, 8);
  EXPECT_GE(a.carried_posture_agrees, 0.9 * a.looks_carried);
  EXPECT_GE(a.gestures_agree_when_carried, 0.9 * a.looks_carried);
  EXPECT_GE(a.shirt_agrees_when_carried, 0.9 * a.looks_carried);
  EXPECT_GE(a.face_found_agrees_when_carried, 0.9 * a.looks_carried);
  // The look's time is printed, not asserted (303 against 468 ms on a quiet
  // machine, 630 against 796 in a CI run: too close for a shared machine);
  // the skipped frames above are the work it saves.
  // Tracks: with any look carried, the tracker of the two modes parts where
  // walkers cross (its input differs by a few px there), and the full mode's
  // own tracks flip between crossing walkers. Without carried looks both
  // agree on 233 of 233; with them, measured 148-169 of 232-233 one way,
  // 140-183 the other (fp32 and int8 pose networks; N = 2, 3, 5: 152, 166,
  // 169). Stated rate asserted: 50 %.
  EXPECT_GE(a.track_consistent, 0.5 * a.people);
  EXPECT_GE(a.track_consistent_from_full, 0.5 * a.people);
}

}  // namespace
}  // namespace pmf::server::testing
