// Which face results and second looks a stream carries to its next frame (no
// models: boxes, keypoints and results are built by hand).
#include "pmf/pipeline/stream_memory.h"

#include "pmf/pipeline/second_look.h"

#include <gtest/gtest.h>

namespace pmf::pipeline {
namespace {

core::Person At(float x, float y, float width = 100, float height = 250) {
  core::Person person;
  person.bbox = {x, y, width, height};
  return person;
}

FaceResult Known(const std::string& id) {
  FaceResult face;
  face.identity_id = id;
  face.name = "Ada";
  face.usable = true;
  face.learned_now = true;
  return face;
}

// A frame at `ms` whose people (at `people`' boxes) had these faces computed then.
void Remember(StreamMemory& memory, const std::vector<core::Person>& people,
              const std::vector<std::optional<FaceResult>>& faces, std::int64_t ms) {
  std::vector<StreamMemory::Seen> seen;
  for (std::size_t i = 0; i < people.size(); ++i) {
    StreamMemory::Seen entry{people[i].bbox, std::nullopt};
    if (faces[i]) entry.face = Carried<FaceResult>{*faces[i], ms};
    seen.push_back(entry);
  }
  memory.Remember(std::move(seen), ms);
}

TEST(StreamMemoryTest, ASettledIdentityIsCarriedUntilItsRecheck) {
  StreamMemory memory;  // face_recheck_ms 1000
  Remember(memory, {At(0, 0), At(300, 0)}, {Known("ada"), Known("ben")}, 1000);
  // 100 ms later both moved 5 px.
  const auto carried = memory.FacesToCarry({At(305, 0), At(5, 0)}, 1100);
  ASSERT_EQ(carried.size(), 2u);
  ASSERT_TRUE(carried[0] && carried[1]);
  EXPECT_EQ(carried[0]->value.identity_id, "ben");
  EXPECT_EQ(carried[1]->value.identity_id, "ada");
  EXPECT_EQ(carried[1]->computed_ms, 1000);
  EXPECT_FALSE(carried[1]->value.learned_now) << "it was learned when it was computed";

  // Carried results keep the time they were computed: at 2000 ms, due again.
  std::vector<StreamMemory::Seen> seen = {{At(5, 0).bbox, carried[1]}};
  memory.Remember(seen, 1900);
  EXPECT_TRUE(memory.FacesToCarry({At(8, 0)}, 1990)[0].has_value());
  memory.Remember(seen, 1990);
  EXPECT_FALSE(memory.FacesToCarry({At(8, 0)}, 2000)[0].has_value());
}

TEST(StreamMemoryTest, NothingUnsettledOrAmbiguousIsCarried) {
  StreamMemory memory;
  FaceResult stranger;  // usable, matched nobody, was not learned (auto-learn off)
  stranger.usable = true;
  Remember(memory, {At(0, 0), At(1000, 0)}, {stranger, std::nullopt}, 1000);
  const auto carried = memory.FacesToCarry({At(2, 0), At(1002, 0)}, 1100);
  EXPECT_FALSE(carried[0]) << "a usable face without identity: looked at again";
  EXPECT_FALSE(carried[1]) << "no face last frame";

  // A borderline match (0.55 of the 0.6 threshold) is looked at again.
  FaceResult borderline = Known("ada");
  borderline.distance = 0.55f;
  Remember(memory, {At(0, 0)}, {borderline}, 1500);
  EXPECT_FALSE(memory.FacesToCarry({At(2, 0)}, 1600)[0]);

  // Two people where one was: neither is clearly the one seen before.
  Remember(memory, {At(0, 0)}, {Known("ada")}, 2000);
  const auto crowded = memory.FacesToCarry({At(10, 0), At(-10, 0)}, 2100);
  EXPECT_FALSE(crowded[0]);
  EXPECT_FALSE(crowded[1]);
  // Somebody else far off is no ambiguity; a box that moved too far is nobody.
  EXPECT_TRUE(memory.FacesToCarry({At(10, 0), At(600, 0)}, 2100)[0]);
  EXPECT_FALSE(memory.FacesToCarry({At(70, 0)}, 2100)[0]) << "IoU 0.18";
}

// A face too small for the quality gate is neither learned nor matched well:
// its "unknown" is carried like an identity, for unknown_face_recheck_ms.
TEST(StreamMemoryTest, AnUnknownFaceTooSmallToLearnIsCarriedUntilItsRecheck) {
  ReuseConfig config;
  config.unknown_face_recheck_ms = 500;
  StreamMemory memory(config);
  FaceResult small;  // matched nobody, failed the gate
  small.usable = false;
  small.eye_px = 12.0f;
  Remember(memory, {At(0, 0)}, {small}, 1000);
  const auto carried = memory.FacesToCarry({At(3, 0)}, 1100);
  ASSERT_TRUE(carried[0].has_value());
  EXPECT_TRUE(carried[0]->value.identity_id.empty());
  EXPECT_EQ(carried[0]->computed_ms, 1000);
  EXPECT_TRUE(memory.FacesToCarry({At(3, 0)}, 1499)[0].has_value());
  EXPECT_FALSE(memory.FacesToCarry({At(3, 0)}, 1500)[0].has_value()) << "due again";

  config.unknown_face_recheck_ms = 0;  // the old way: unknown faces every frame
  StreamMemory every_frame(config);
  Remember(every_frame, {At(0, 0)}, {small}, 1000);
  EXPECT_FALSE(every_frame.FacesToCarry({At(3, 0)}, 1100)[0].has_value());
}

core::Person Walker(float x, float y, float height, float legs_apart) {
  core::Person person = At(x, y, /*width=*/0.4f * height, height);
  for (std::size_t k = 0; k < core::kNumKeypoints; ++k) {
    person.keypoints[k] = {x + 0.2f * height, y + height * static_cast<float>(k) / 18.0f, 0.9f};
  }
  // Ankles: apart by `legs_apart` box heights.
  person.at(core::KeypointId::kLeftAnkle).x += 0.5f * legs_apart * height;
  person.at(core::KeypointId::kRightAnkle).x -= 0.5f * legs_apart * height;
  return person;
}

TEST(SecondLookTest, KeypointChangeIgnoresWhereTheBoxWentAndSeesTheLegs) {
  const core::Person then = Walker(/*x=*/100, /*y=*/50, /*height=*/90, /*legs_apart=*/0.1f);
  EXPECT_NEAR(KeypointChange(then, then, 0.3f), 0.0, 1e-9);
  // Walked 12 px to the right, same shape: no change.
  EXPECT_NEAR(KeypointChange(then, Walker(112, 50, 90, 0.1f), 0.3f), 0.0, 1e-5);
  // Ankles 0.9 box heights further apart: each moved 0.45 of 18 keypoints.
  EXPECT_NEAR(KeypointChange(then, Walker(100, 50, 90, 1.0f), 0.3f), 2 * 0.45 / 18, 1e-5);
  // Keypoints the network is unsure of (score < 0.3) do not count.
  core::Person unsure = Walker(100, 50, 90, 1.0f);
  for (core::Keypoint& k : unsure.keypoints) k.score = 0.1f;
  EXPECT_EQ(KeypointChange(then, unsure, 0.3f), 0.0);
}

TEST(SecondLookTest, ALookIsDueForANewPersonEveryNFramesOrWhenTheBodyChanged) {
  ReuseConfig config;
  config.second_look_every_frames = 5;
  config.second_look_max_keypoint_change = 0.1;
  const core::Person now = Walker(100, 50, 90, 0.1f);
  EXPECT_TRUE(NeedsSecondLook(std::nullopt, now, config, 0.3f)) << "new to the stream";
  SecondLook last{now, now, {}, /*looked_ms=*/1000, /*frames_since=*/0};
  EXPECT_FALSE(NeedsSecondLook(last, Walker(104, 50, 90, 0.1f), config, 0.3f));
  last.frames_since = 3;
  EXPECT_FALSE(NeedsSecondLook(last, now, config, 0.3f)) << "the 4th frame after the look";
  last.frames_since = 4;
  EXPECT_TRUE(NeedsSecondLook(last, now, config, 0.3f)) << "the 5th: due";
  last.frames_since = 0;
  // Sat down: hips, knees and ankles 0.4 box heights further up.
  core::Person sitting = now;
  for (std::size_t k = 11; k < core::kNumKeypoints - 1; ++k) sitting.keypoints[k].y -= 0.4f * 90;
  EXPECT_GT(KeypointChange(last.whole_frame, sitting, 0.3f), 0.1);
  EXPECT_TRUE(NeedsSecondLook(last, sitting, config, 0.3f));
  config.second_look_every_frames = 0;
  EXPECT_TRUE(NeedsSecondLook(last, now, config, 0.3f)) << "0 = a look on every frame";
}

TEST(StreamMemoryTest, ASecondLookGoesToTheContinuingPersonApartFromTheFaces) {
  StreamMemory memory;
  const core::Person small = Walker(100, 50, 90, 0.1f);
  geometry::PostureResult standing;
  standing.posture = geometry::Posture::kStanding;
  memory.RememberSecondLooks(
      {{small.bbox, SecondLook{small, small, standing, 1000, 0}}, {At(400, 0).bbox, std::nullopt}},
      1000);
  const auto looks = memory.SecondLooks({At(402, 0), Walker(103, 50, 90, 0.1f)}, 1033);
  ASSERT_EQ(looks.size(), 2u);
  EXPECT_FALSE(looks[0].has_value()) << "not small: never looked at";
  ASSERT_TRUE(looks[1].has_value());
  EXPECT_EQ(looks[1]->posture.posture, geometry::Posture::kStanding);
  EXPECT_EQ(looks[1]->looked_ms, 1000);
  EXPECT_FALSE(memory.FacesToCarry({At(402, 0)}, 1033)[0].has_value()) << "no faces remembered";
  EXPECT_FALSE(memory.SecondLooks({small}, 2001)[0].has_value()) << "the stream paused";
}

TEST(StreamMemoryTest, APauseOrTimeGoingBackCarriesNothing) {
  StreamMemory memory;  // max_frame_gap_ms 1000
  Remember(memory, {At(0, 0)}, {Known("ada")}, 10'000);
  EXPECT_FALSE(memory.FacesToCarry({At(0, 0)}, 11'001)[0]);
  EXPECT_FALSE(memory.FacesToCarry({At(0, 0)}, 9'000)[0]);
  EXPECT_TRUE(memory.FacesToCarry({At(0, 0)}, 10'500)[0]);
  // An older frame arriving late does not replace the newer one.
  Remember(memory, {At(500, 0)}, {Known("ben")}, 9'500);
  EXPECT_EQ(memory.FacesToCarry({At(0, 0)}, 10'500)[0]->value.identity_id, "ada");
}

TEST(StreamMemoryTest, AMeshCropGoesToTheContinuingPersonApartFromTheFaces) {
  StreamMemory memory;
  Remember(memory, {At(0, 0)}, {Known("ada")}, 1000);
  const face::FaceCrop ada_crop{/*centre=*/{50, 30}, /*side=*/40, /*angle_rad=*/0.1f};
  memory.RememberMeshCrops({{At(0, 0).bbox, ada_crop}, {At(300, 0).bbox, std::nullopt}}, 1000);
  // 100 ms later both moved 5 px, in the other order.
  const auto carried = memory.MeshCropsToCarry({At(305, 0), At(5, 0)}, 1100);
  ASSERT_EQ(carried.size(), 2u);
  EXPECT_FALSE(carried[0].has_value()) << "the mesh did not answer for him";
  ASSERT_TRUE(carried[1].has_value());
  EXPECT_FLOAT_EQ(carried[1]->centre.x, 50.0f);
  EXPECT_FLOAT_EQ(carried[1]->side, 40.0f);
  // The crops did not replace the faces, nor the other way round.
  EXPECT_TRUE(memory.FacesToCarry({At(5, 0)}, 1100)[0].has_value());
  Remember(memory, {At(5, 0)}, {Known("ada")}, 1100);
  EXPECT_TRUE(memory.MeshCropsToCarry({At(8, 0)}, 1200)[0].has_value());
  // A pause, time going back or a stranger's place carry nothing.
  EXPECT_FALSE(memory.MeshCropsToCarry({At(0, 0)}, 2001)[0].has_value());
  EXPECT_FALSE(memory.MeshCropsToCarry({At(0, 0)}, 900)[0].has_value());
  EXPECT_FALSE(memory.MeshCropsToCarry({At(600, 0)}, 1100)[0].has_value());
}

TEST(StreamMemoryTest, ReuseConfigRejectsNonsense) {
  EXPECT_TRUE(ReuseConfig{}.Validate().ok());
  ReuseConfig config;
  config.face_recheck_ms = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.min_overlap = 0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.min_overlap_ratio = 0.5;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.unknown_face_recheck_ms = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.second_look_every_frames = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.second_look_max_keypoint_change = -0.1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.far_people_every_frames = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
}

// The far people of a tile pass are carried until the next one is due
// (far_people_every_frames), never over a pause or back in time.
TEST(StreamMemoryTest, FarPeopleAreCarriedUntilTheNextTilePassIsDue) {
  ReuseConfig config;
  config.far_people_every_frames = 3;  // tiles on frames 0, 3, 6, ...
  StreamMemory memory(config);
  EXPECT_FALSE(memory.FarPeopleToCarry(1000).has_value()) << "a new stream runs the tiles";
  memory.RememberFarPeople({{At(600, 200, 30, 80)}, /*found_ms=*/1000, /*frames_since=*/0}, 1000);
  auto carried = memory.FarPeopleToCarry(1033);
  ASSERT_TRUE(carried.has_value());
  ASSERT_EQ(carried->people.size(), 1u);
  EXPECT_FLOAT_EQ(carried->people[0].bbox.x, 600.0f);
  EXPECT_EQ(carried->found_ms, 1000);
  memory.RememberFarPeople({carried->people, carried->found_ms, 1}, 1033);
  ASSERT_TRUE(memory.FarPeopleToCarry(1066).has_value()) << "frame 2 of 3";
  memory.RememberFarPeople({carried->people, carried->found_ms, 2}, 1066);
  EXPECT_FALSE(memory.FarPeopleToCarry(1100).has_value()) << "frame 3: the tiles are due";
  // Only the newest frame counts; a pause or time going back carries nothing.
  memory.RememberFarPeople({{At(100, 200, 30, 80)}, 1100, 0}, 1100);
  memory.RememberFarPeople({{At(600, 200, 30, 80)}, 900, 0}, 900);
  EXPECT_FLOAT_EQ(memory.FarPeopleToCarry(1133)->people[0].bbox.x, 100.0f);
  EXPECT_FALSE(memory.FarPeopleToCarry(2101).has_value());
  EXPECT_FALSE(memory.FarPeopleToCarry(1099).has_value());
  // 0 or 1: the tiles run on every frame.
  for (const int every : {0, 1}) {
    config.far_people_every_frames = every;
    StreamMemory each_frame(config);
    each_frame.RememberFarPeople({{At(600, 200, 30, 80)}, 1000, 0}, 1000);
    EXPECT_FALSE(each_frame.FarPeopleToCarry(1033).has_value()) << every;
  }
}

// Past its re-check a carried identity is not carried, but a fresh look may
// still expect it (face_gallery::Gallery::Sighting::expected_id); a stream that
// paused expects nothing.
TEST(StreamMemoryTest, AContinuingPersonsIdentityIsExpectedAfterItsRecheck) {
  StreamMemory memory;  // face_recheck_ms 1000, max_frame_gap_ms 1000
  FaceResult borderline = Known("ada");
  borderline.distance = 0.48f;  // beyond max_carried_distance: never carried
  Remember(memory, {At(0, 0), At(300, 0), At(600, 0)}, {borderline, Known("ben"), std::nullopt},
           1000);
  EXPECT_FALSE(memory.FacesToCarry({At(5, 0)}, 1100)[0].has_value());
  const auto expected = memory.PreviousIdentities({At(305, 0), At(5, 0), At(605, 0)}, 1100);
  ASSERT_EQ(expected.size(), 3u);
  EXPECT_EQ(expected[0], "ben");
  EXPECT_EQ(expected[1], "ada");
  EXPECT_EQ(expected[2], "") << "no face there before";
  EXPECT_EQ(memory.PreviousIdentities({At(5, 0)}, 2500)[0], "") << "the stream paused";
}

}  // namespace
}  // namespace pmf::pipeline
