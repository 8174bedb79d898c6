// The tracker through the real server with the real models: stable track ids
// for a stream, the tracker RPCs, the people queries, and StreamAnalyze over
// frames of a real video.
//
// Photo: face-api sample2.jpg, three women on a sofa, all sitting with their
// knees up, black / gray / black tops (tests/pipeline/labels/people.txt).
// Video: opencv's vtest.avi (768x576, 10 fps, pedestrians walking).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <google/protobuf/util/time_util.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pmf/core/paths.h"
#include "tests/server/test_server.h"

namespace pmf::server::testing {
namespace {

using google::protobuf::util::TimeUtil;
using ::testing::HasSubstr;

class TrackingServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = ReadBytes(core::DataDir() / "face-api" / "sample2.jpg");
    ASSERT_FALSE(photo_.empty()) << "run scripts/setup";
    auto started = StartRealModelServer();
    ASSERT_TRUE(started.ok()) << started.status();
    running_ = *std::move(started);
  }

  pmf::v1::AnalyzeResponse AnalyzeAt(std::int64_t ms) {
    pmf::v1::AnalyzeRequest request;
    request.set_image(photo_);
    request.set_stream_id("sofa");
    *request.mutable_timestamp() = TimeUtil::MillisecondsToTimestamp(ms);
    pmf::v1::AnalyzeResponse response;
    const grpc::Status status = Analyze(running_, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  std::string photo_;
  InProcessServer running_;
};

std::vector<std::string> TrackIds(const pmf::v1::AnalyzeResponse& response) {
  std::vector<std::string> ids;
  for (const pmf::v1::Person& person : response.people()) ids.push_back(person.track_id());
  return ids;
}

TEST_F(TrackingServerTest, TheSameThreePeopleKeepTheirTracks) {
  const std::int64_t t0 = 1'700'000'000'000;
  const auto first = AnalyzeAt(t0);
  ASSERT_EQ(first.people_size(), 3);
  const std::vector<std::string> ids = TrackIds(first);
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 3u) << "three tracks";
  for (int frame = 1; frame <= 3; ++frame) {
    const auto again = AnalyzeAt(t0 + 100 * frame);  // 10 fps
    ASSERT_EQ(again.people_size(), 3);
    EXPECT_EQ(TrackIds(again), ids) << "frame " << frame;
    for (const pmf::v1::Person& person : again.people()) EXPECT_GT(person.track_score(), 0.5f);
  }
  // Without a stream_id nothing is tracked.
  pmf::v1::AnalyzeRequest one_off;
  one_off.set_image(photo_);
  pmf::v1::AnalyzeResponse response;
  ASSERT_TRUE(Analyze(running_, one_off, &response).ok());
  for (const pmf::v1::Person& person : response.people()) EXPECT_TRUE(person.track_id().empty());

  pmf::v1::ListTrackedPeopleRequest list;
  list.set_stream_id("sofa");
  pmf::v1::ListTrackedPeopleResponse tracked;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->ListTrackedPeople(&context, list, &tracked).ok());
  }
  ASSERT_EQ(tracked.people_size(), 3);
  for (const pmf::v1::TrackedPerson& person : tracked.people()) {
    EXPECT_EQ(person.weight(), 4.0);
    EXPECT_EQ(person.stream_id(), "sofa");
    EXPECT_EQ(TimeUtil::TimestampToMilliseconds(person.last_seen()), t0 + 300);
    EXPECT_GT(person.forget_score(), 0.0);
    EXPECT_TRUE(person.has_last_seen_as());
  }
}

TEST_F(TrackingServerTest, RolesQueriesDescriptionsAndReset) {
  const auto response = AnalyzeAt(1'700'000'000'000);
  ASSERT_EQ(response.people_size(), 3);
  const std::string id = response.people(0).track_id();

  pmf::v1::SetTrackRoleRequest vip;
  vip.set_stream_id("sofa");
  vip.set_track_id(id);
  vip.set_role(pmf::v1::TRACK_ROLE_VIP);
  pmf::v1::TrackedPerson updated;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->SetTrackRole(&context, vip, &updated).ok());
  }
  EXPECT_EQ(updated.role(), pmf::v1::TRACK_ROLE_VIP);

  // All three sit (labels); nobody is lying.
  pmf::v1::FindPeopleRequest sitting;
  sitting.set_stream_id("sofa");
  sitting.set_posture(pmf::v1::POSTURE_SITTING);
  pmf::v1::FindPeopleResponse found;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->FindPeople(&context, sitting, &found).ok());
  }
  EXPECT_EQ(found.people_size(), 3);
  pmf::v1::FindPeopleRequest lying = sitting;
  lying.set_posture(pmf::v1::POSTURE_LYING);
  {
    grpc::ClientContext context;
    found.Clear();
    ASSERT_TRUE(running_.People()->FindPeople(&context, lying, &found).ok());
  }
  EXPECT_EQ(found.people_size(), 0);
  // Who looks at the robot? Not the left woman (turned to her right) nor the
  // middle one (looking down): tests/pipeline/labels/attention.txt.
  pmf::v1::FindPeopleRequest attending;
  attending.set_stream_id("sofa");
  attending.set_attending(true);
  {
    grpc::ClientContext context;
    found.Clear();
    ASSERT_TRUE(running_.People()->FindPeople(&context, attending, &found).ok());
  }
  for (const pmf::v1::TrackedPerson& person : found.people()) {
    EXPECT_TRUE(person.last_seen_as().attention().attending());
    EXPECT_GT(person.last_seen_as().keypoints(0).x(), 1200.0f)  // nose: the right woman's
        << "the left and middle women look away";
  }

  pmf::v1::DescribePersonRequest describe;
  describe.set_stream_id("sofa");
  describe.set_track_id(id);
  pmf::v1::DescribePersonResponse sentence;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->DescribePerson(&context, describe, &sentence).ok());
  }
  std::printf("DescribePerson: \"%s\"\n", sentence.sentence().c_str());
  EXPECT_THAT(sentence.sentence(), HasSubstr("sitting"));
  EXPECT_THAT(sentence.sentence(), HasSubstr("shirt"));
  EXPECT_THAT(sentence.sentence(), HasSubstr("metres"));

  pmf::v1::ResetTrackerRequest reset;
  reset.set_stream_id("sofa");
  pmf::v1::ResetTrackerResponse removed;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(running_.People()->ResetTracker(&context, reset, &removed).ok());
  }
  EXPECT_EQ(removed.removed_tracks(), 3);
  {
    grpc::ClientContext context;
    EXPECT_EQ(running_.People()->DescribePerson(&context, describe, &sentence).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
}

// 80 frames (8 s) of pedestrians through one StreamAnalyze call: every
// person gets a track, tracks persist across frames.
TEST_F(TrackingServerTest, StreamAnalyzeTracksWalkersInARealVideo) {
  cv::VideoCapture video((core::DataDir() / "opencv" / "vtest.avi").string());
  ASSERT_TRUE(video.isOpened()) << "run scripts/setup";
  grpc::ClientContext context;
  auto stream = running_.People()->StreamAnalyze(&context);
  std::map<std::string, int> frames_per_track;
  int frames = 0, people = 0, zone_entries_expected = 0;
  std::map<std::string, int> events_by_kind;
  cv::Mat frame;
  for (int i = 0; i < 80 && video.read(frame); ++i) {
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", frame, jpeg);
    pmf::v1::AnalyzeRequest request;
    request.set_image(std::string(jpeg.begin(), jpeg.end()));
    *request.mutable_timestamp() = TimeUtil::MillisecondsToTimestamp(100 * i);  // 10 fps
    ASSERT_TRUE(stream->Write(request));
    pmf::v1::AnalyzeResponse response;
    ASSERT_TRUE(stream->Read(&response));
    EXPECT_FALSE(response.stream_id().empty());
    ++frames;
    for (const pmf::v1::Person& person : response.people()) {
      ASSERT_FALSE(person.track_id().empty());
      // A new track enters the zone it appears in, with this frame's time.
      if (!frames_per_track.contains(person.track_id()) && person.zone() > 0) {
        ++zone_entries_expected;
      }
      ++frames_per_track[person.track_id()];
      ++people;
    }
    for (const pmf::v1::SocialEvent& event : response.events()) {
      EXPECT_EQ(TimeUtil::TimestampToMilliseconds(event.timestamp()), 100 * i);
      EXPECT_TRUE(frames_per_track.contains(event.track_id()));
      ++events_by_kind[pmf::v1::SocialEventKind_Name(event.kind())];
    }
  }
  stream->WritesDone();
  ASSERT_TRUE(stream->Finish().ok());
  double mean_length = 0;
  for (const auto& [id, count] : frames_per_track) mean_length += count;
  mean_length /= static_cast<double>(frames_per_track.size());
  std::printf("vtest.avi, %d frames: %d detections, %zu tracks, mean track length %.1f frames\n",
              frames, people, frames_per_track.size(), mean_length);
  EXPECT_EQ(frames, 80);
  EXPECT_GT(people, 80) << "several walkers per frame";
  // Tracks last: far fewer tracks than detections.
  EXPECT_LT(static_cast<double>(frames_per_track.size()), people / 4.0);
  // Walkers seen from a first floor, all far away: each new track enters
  // zone 3 and nobody waves at the camera.
  for (const auto& [kind, count] : events_by_kind) std::printf("  %s: %d\n", kind.c_str(), count);
  EXPECT_GE(events_by_kind["SOCIAL_EVENT_ENTERED_ZONE"], zone_entries_expected);
  EXPECT_GT(zone_entries_expected, 0);
  EXPECT_EQ(events_by_kind["SOCIAL_EVENT_STARTED_WAVING"], 0);
}

}  // namespace
}  // namespace pmf::server::testing
