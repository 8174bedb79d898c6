// Gallery::ObserveFrame: the faces of one frame are different people (one
// identity per frame at most), and a borderline match teaches nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pmf/face_gallery/frame_assignment.h"
#include "pmf/face_gallery/gallery.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FreshDir;
using testing::RandomEmbedding;

// AtDistance moves in a random direction: two such moves from one point are
// nearly orthogonal in 128-D, so their distance is ~sqrt(a^2 + b^2), to this.
constexpr float kOrthogonalTolerance = 0.05f;

std::unique_ptr<Gallery> OpenFresh(std::string_view name) {
  GalleryConfig config;
  config.path = FreshDir(name) / "faces.db";
  auto gallery = testing::OpenTestGallery(config);
  EXPECT_TRUE(gallery.ok()) << gallery.status();
  return gallery.ok() ? std::move(*gallery) : nullptr;
}

std::string Learned(Gallery& gallery, const Embedding& e) {
  auto match = gallery.Observe(e, "", /*now_ms=*/1, nullptr);
  EXPECT_TRUE(match.ok() && match->has_value());
  return match.ok() && match->has_value() ? (*match)->identity.id : "";
}

std::vector<Gallery::Sighted> Frame(Gallery& gallery, const std::vector<Embedding>& faces,
                                    std::vector<std::string> taken = {}) {
  std::vector<Gallery::Sighting> sightings;
  for (const Embedding& e : faces) sightings.push_back({e, "", /*may_learn=*/true});
  auto sighted = gallery.ObserveFrame(sightings, taken, /*now_ms=*/2);
  EXPECT_TRUE(sighted.ok()) << sighted.status();
  return sighted.ok() ? *sighted : std::vector<Gallery::Sighted>(faces.size());
}

TEST(AssignFacesOneToOneTest, NearestPairsFirstEachIdentityOnce) {
  const std::vector<FaceCandidate> candidates = {{/*face=*/0, /*identity=*/7, /*distance=*/0.55f},
                                                 {/*face=*/1, /*identity=*/7, /*distance=*/0.30f},
                                                 {/*face=*/0, /*identity=*/9, /*distance=*/0.58f},
                                                 {/*face=*/2, /*identity=*/9, /*distance=*/0.59f}};
  const auto assigned = AssignFacesOneToOne(candidates, /*faces=*/4);
  ASSERT_EQ(assigned.size(), 4u);
  ASSERT_TRUE(assigned[0] && assigned[1]);
  EXPECT_EQ(assigned[1]->identity, 7u);  // the nearer face keeps identity 7
  EXPECT_EQ(assigned[0]->identity, 9u);  // the other takes its next nearest
  EXPECT_FLOAT_EQ(assigned[0]->distance, 0.58f);
  EXPECT_FALSE(assigned[2]);  // 9 is taken by a nearer face
  EXPECT_FALSE(assigned[3]);  // no candidate
}

// face-api sample2 (issue 18): two women matched one stranger (at 0.59 and
// 0.55, under the former 0.6 threshold); now the nearer keeps it and the
// other is somebody new.
TEST(GalleryFrameTest, TwoFacesNearOneIdentityGetItOnce) {
  auto gallery = OpenFresh("two_near_one");
  ASSERT_NE(gallery, nullptr);
  const Embedding stranger = RandomEmbedding(1);
  const std::string id = Learned(*gallery, stranger);
  const auto sighted =
      Frame(*gallery, {AtDistance(stranger, 0.48f, 2), AtDistance(stranger, 0.42f, 3)});
  ASSERT_TRUE(sighted[0].match && sighted[1].match);
  EXPECT_EQ(sighted[1].match->identity.id, id);
  EXPECT_FALSE(sighted[1].learned_now);
  EXPECT_NE(sighted[0].match->identity.id, id);
  EXPECT_TRUE(sighted[0].learned_now);
  EXPECT_EQ(gallery->size(), 2u);
}

TEST(GalleryFrameTest, AFaceWhoseNearestIsTakenMatchesItsNextNearest) {
  auto gallery = OpenFresh("next_nearest");
  ASSERT_NE(gallery, nullptr);
  const Embedding a = RandomEmbedding(4);
  const Embedding b = AtDistance(a, 0.35f, 5);  // a look-alike, a different identity
  const std::string id_a = Learned(*gallery, a);
  const std::string id_b = gallery
                               ->ObserveFrame(std::vector<Gallery::Sighting>{{b, "", true}},
                                              std::vector<std::string>{id_a}, 1)
                               ->front()
                               .match->identity.id;
  ASSERT_NE(id_a, id_b);
  const Embedding near_a = AtDistance(a, 0.10f, 6);
  const Embedding between = AtDistance(a, 0.25f, 7);  // ~0.43 from b
  ASSERT_NEAR(Distance(between, b), 0.43f, kOrthogonalTolerance);
  const auto sighted = Frame(*gallery, {between, near_a});
  ASSERT_TRUE(sighted[0].match && sighted[1].match);
  EXPECT_EQ(sighted[1].match->identity.id, id_a);
  EXPECT_EQ(sighted[0].match->identity.id, id_b);
  EXPECT_FALSE(sighted[0].learned_now || sighted[1].learned_now);
}

// A stream carries person P's identity; another face of the frame that looks
// like P is not P.
TEST(GalleryFrameTest, AnIdentityCarriedForAnotherPersonIsNotGivenAgain) {
  auto gallery = OpenFresh("taken");
  ASSERT_NE(gallery, nullptr);
  const Embedding p = RandomEmbedding(8);
  const std::string id = Learned(*gallery, p);
  const auto sighted = Frame(*gallery, {AtDistance(p, 0.2f, 9)}, {id});
  ASSERT_TRUE(sighted[0].match);
  EXPECT_NE(sighted[0].match->identity.id, id);
  EXPECT_TRUE(sighted[0].learned_now);
}

TEST(GalleryFrameTest, ABorderlineMatchIsReportedButNotLearnedFrom) {
  auto gallery = OpenFresh("borderline");
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(10);
  const std::string id = Learned(*gallery, face);
  const auto borderline = Frame(*gallery, {AtDistance(face, 0.48f, 11)});
  ASSERT_TRUE(borderline[0].match);
  EXPECT_EQ(borderline[0].match->identity.id, id);
  EXPECT_EQ(borderline[0].match->identity.embeddings, 1) << "0.48 > max_learn_distance 0.45";
  const auto clear = Frame(*gallery, {AtDistance(face, 0.40f, 12)});
  ASSERT_TRUE(clear[0].match);
  EXPECT_EQ(clear[0].match->identity.embeddings, 2);
  // A name given is taken at its word: LearnFace still adds the view.
  const auto named = gallery->Learn(AtDistance(face, 0.49f, 13), "Ada", "", 3);
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_EQ(named->id, id);
  EXPECT_EQ(named->embeddings, 3);
}

TEST(GalleryFrameTest, AFaceThatMayNotLearnIsOnlyMatched) {
  auto gallery = OpenFresh("may_not_learn");
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(14);
  const std::string id = Learned(*gallery, face);
  Embedding nan = RandomEmbedding(15);
  nan[3] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Gallery::Sighting> blurry = {
      {AtDistance(face, 0.3f, 16), "", false}, {RandomEmbedding(17), "", false}, {nan, "", false}};
  auto sighted = gallery->ObserveFrame(blurry, {}, 5);
  ASSERT_TRUE(sighted.ok()) << sighted.status();
  ASSERT_TRUE((*sighted)[0].match);
  EXPECT_EQ((*sighted)[0].match->identity.id, id);
  EXPECT_EQ((*sighted)[0].match->identity.embeddings, 1);
  EXPECT_FALSE((*sighted)[1].match) << "a stranger that may not learn is not learned";
  EXPECT_FALSE((*sighted)[2].match);
  EXPECT_EQ(gallery->size(), 1u);
  // A non-finite face that would learn is refused before anything changes.
  const std::vector<Gallery::Sighting> bad = {{RandomEmbedding(18), "", true}, {nan, "", true}};
  EXPECT_EQ(gallery->ObserveFrame(bad, {}, 6).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(gallery->size(), 1u);
}

// Issue 18: dlib's 0.6 gave different people of real group photos one
// identity; the default is 0.5 (GalleryConfig::match_threshold says why).
TEST(GalleryFrameTest, TheDefaultThresholdMatchesWithinHalfAUnitOnly) {
  auto gallery = OpenFresh("threshold");
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(19);
  const std::string id = Learned(*gallery, face);
  const auto within = gallery->Find(AtDistance(face, 0.49f, 20));
  ASSERT_TRUE(within.has_value());
  EXPECT_EQ(within->identity.id, id);
  EXPECT_FALSE(gallery->Find(AtDistance(face, 0.55f, 21)).has_value());
}

// On a stream, the identity the same person had a moment ago matches up to
// tracked_match_threshold (0.6); for anybody else the match threshold holds.
TEST(GalleryFrameTest, AnExpectedIdentityMatchesUpToTheTrackedThreshold) {
  auto gallery = OpenFresh("expected");
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(22);
  const std::string id = Learned(*gallery, face);
  const Embedding turned = AtDistance(face, 0.55f, 23);
  const std::vector<Gallery::Sighting> tracked = {{turned, "", true, id}};
  auto sighted = gallery->ObserveFrame(tracked, {}, 7);
  ASSERT_TRUE(sighted.ok() && (*sighted)[0].match);
  EXPECT_EQ((*sighted)[0].match->identity.id, id);
  EXPECT_EQ((*sighted)[0].match->identity.embeddings, 1) << "0.55 is not learned from";
  const std::vector<Gallery::Sighting> too_far = {{AtDistance(face, 0.65f, 24), "", true, id}};
  sighted = gallery->ObserveFrame(too_far, {}, 8);
  ASSERT_TRUE(sighted.ok() && (*sighted)[0].match);
  EXPECT_TRUE((*sighted)[0].learned_now) << "beyond 0.6 even continuity is not enough";
  const auto unexpected = Frame(*gallery, {AtDistance(face, 0.55f, 25)});
  ASSERT_TRUE(unexpected[0].match);
  EXPECT_NE(unexpected[0].match->identity.id, id);
}

TEST(GalleryFrameTest, MaxLearnDistanceMustLieBetweenTheOtherTwo) {
  GalleryConfig config;
  config.path = "faces.db";
  for (float bad : {0.05f, 0.1f, 0.51f, std::numeric_limits<float>::quiet_NaN()}) {
    config.max_learn_distance = bad;
    EXPECT_FALSE(config.Validate().ok()) << bad;
  }
  config.max_learn_distance = 0.5f;
  EXPECT_TRUE(config.Validate().ok());
}

}  // namespace
}  // namespace pmf::face_gallery
