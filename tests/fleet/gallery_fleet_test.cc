// Galleries of a fleet (issue 22, docs/fleet.md): two or three Gallery
// objects, each over its own PostgresGalleryStore connection to one real
// PostgreSQL, as separate pmf-servers would be. What one learns, renames or
// forgets the others apply (by CatchUp, or by a GalleryFollower woken by the
// store's notification); a stranger learned by two at once becomes one
// identity; a gallery opened while the database is down loads when it is up.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../face_gallery/test_faces.h"
#include "../face_gallery/test_stores.h"
#include "absl/strings/str_cat.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/face_gallery/gallery_follower.h"
#include "pmf/face_gallery/postgres_gallery_store.h"
#include "postgres_server.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FreshDir;
using testing::RandomEmbedding;
using Clock = std::chrono::steady_clock;

// [ms] How long a change may take to reach another gallery in these tests:
// the target for a fleet's median propagation. A follower is woken by
// the notification within milliseconds; its fallback poll is kCatchUpEveryMs.
constexpr int kPropagationLimitMs = 500;

class GalleryFleetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(testing::SharedPostgres(), nullptr);
    url_ = testing::PostgresUrlFor(FreshDir("fleet") / "faces.db");
  }

  std::unique_ptr<Gallery> OpenServer(PostgresStoreOptions options = {}) {
    auto store = PostgresGalleryStore::Open(url_, options);
    EXPECT_TRUE(store.ok()) << store.status();
    if (!store.ok()) return nullptr;
    auto gallery = Gallery::Open(GalleryConfig{}, *std::move(store));
    EXPECT_TRUE(gallery.ok()) << gallery.status();
    return gallery.ok() ? *std::move(gallery) : nullptr;
  }

  // Polls `done` until it holds or kPropagationLimitMs pass after `start`;
  // the time from `start`.
  template <typename Done>
  static std::optional<double> WaitMs(Done done, Clock::time_point start = Clock::now()) {
    while (Clock::now() - start < std::chrono::milliseconds(kPropagationLimitMs)) {
      if (done()) return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::nullopt;
  }

  std::string url_;
};

std::optional<std::string> NameSeen(const Gallery& gallery, const Embedding& face) {
  const std::optional<Match> match = gallery.Find(face);
  if (!match) return std::nullopt;
  return match->identity.name;
}

// The one identity `gallery` holds; a test failure (and nullopt) otherwise.
std::optional<Identity> TheOnlyIdentity(const Gallery& gallery) {
  const auto listed = gallery.List();
  EXPECT_TRUE(listed.ok()) << listed.status();
  if (!listed.ok()) return std::nullopt;
  EXPECT_EQ(listed->size(), 1u);
  if (listed->size() != 1) return std::nullopt;
  return listed->front();
}

TEST_F(GalleryFleetTest, WhatOneServerLearnsAnotherRecognisesAfterCatchUp) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  const Embedding ada = RandomEmbedding(1);
  auto learned = a->Learn(ada, "Ada", "jpeg", 1000);
  ASSERT_TRUE(learned.ok()) << learned.status();
  EXPECT_FALSE(b->Find(ada).has_value());  // not yet applied on b
  ASSERT_TRUE(b->CatchUp().ok());
  const std::optional<Match> seen = b->Find(AtDistance(ada, 0.2f, 2));
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->identity.id, learned->id);
  EXPECT_EQ(seen->identity.name, "Ada");
  EXPECT_EQ(seen->identity.embeddings, 1);

  // A second view, a rename and the fleet's auto-learn switch travel too.
  ASSERT_TRUE(a->Learn(AtDistance(ada, 0.3f, 3), "Ada", "", 2000).ok());
  ASSERT_TRUE(a->Rename(learned->id, "Ada L.").ok());
  ASSERT_TRUE(a->SetAutoLearn(false).ok());
  ASSERT_TRUE(b->CatchUp().ok());
  auto on_b = b->Get(learned->id);
  ASSERT_TRUE(on_b.ok()) << on_b.status();
  EXPECT_EQ(on_b->name, "Ada L.");
  EXPECT_EQ(on_b->embeddings, 2);
  EXPECT_FALSE(b->auto_learn());
  // A server started later takes the switch from the database, not its config.
  auto c = OpenServer();
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->auto_learn());
  EXPECT_EQ(c->size(), 1u);
}

TEST_F(GalleryFleetTest, ForgetOnOneServerIsForgottenOnEveryOther) {
  auto a = OpenServer();
  auto b = OpenServer();
  auto c = OpenServer();
  ASSERT_TRUE(a && b && c);
  const Embedding bo = RandomEmbedding(10);
  auto learned = a->Learn(bo, "Bo", "jpeg", 1000);
  ASSERT_TRUE(learned.ok());
  ASSERT_TRUE(b->CatchUp().ok());
  ASSERT_TRUE(c->CatchUp().ok());
  ASSERT_TRUE(c->Find(bo).has_value());
  ASSERT_TRUE(b->Forget(learned->id).ok());
  ASSERT_TRUE(a->CatchUp().ok());
  ASSERT_TRUE(c->CatchUp().ok());
  EXPECT_FALSE(a->Find(bo).has_value());
  EXPECT_FALSE(c->Find(bo).has_value());
  EXPECT_EQ(a->Get(learned->id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(a->size(), 0u);
  EXPECT_EQ(c->size(), 0u);
}

TEST_F(GalleryFleetTest, AFollowerAppliesChangesWithinMilliseconds) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  GalleryFollower follower(*b, nullptr);
  std::vector<double> learn_ms;
  std::vector<double> forget_ms;
  std::vector<double> forget_call_ms;  // a's Forget: commit and VACUUM FULL
  for (std::uint32_t round = 0; round < 5; ++round) {
    const Embedding face = RandomEmbedding(100 + round);
    const std::string name = absl::StrCat("Person ", round);
    // From the call on a, so a's own commit counts.
    const auto learn_start = Clock::now();
    auto learned = a->Learn(face, name, "", 1000 + round);
    ASSERT_TRUE(learned.ok()) << learned.status();
    const auto seen = WaitMs([&] { return NameSeen(*b, face) == name; }, learn_start);
    ASSERT_TRUE(seen.has_value()) << "round " << round << ": not on b within "
                                  << kPropagationLimitMs << " ms";
    learn_ms.push_back(*seen);
    const auto forget_start = Clock::now();
    ASSERT_TRUE(a->Forget(learned->id).ok());
    forget_call_ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - forget_start).count());
    const auto gone = WaitMs([&] { return !b->Find(face).has_value(); }, forget_start);
    ASSERT_TRUE(gone.has_value()) << "round " << round;
    forget_ms.push_back(*gone);
  }
  std::sort(learn_ms.begin(), learn_ms.end());
  std::sort(forget_ms.begin(), forget_ms.end());
  std::sort(forget_call_ms.begin(), forget_call_ms.end());
  std::printf("learn on a -> found on b: median %.1f ms, worst %.1f ms\n", learn_ms[2],
              learn_ms.back());
  std::printf(
      "forget on a -> gone on b: median %.1f ms, worst %.1f ms (a's Forget call alone: "
      "median %.1f ms)\n",
      forget_ms[2], forget_ms.back(), forget_call_ms[2]);
}

TEST_F(GalleryFleetTest, AStrangerLearnedByTwoServersAtOnceBecomesOneIdentity) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  // The same person in front of two robots: two views 0.25 apart, each
  // server auto-learning before it has heard of the other's.
  const Embedding view_a = RandomEmbedding(20);
  const Embedding view_b = AtDistance(view_a, 0.25f, 21);
  bool learned_now = false;
  auto on_a = a->Observe(view_a, "", 1000, &learned_now);
  ASSERT_TRUE(on_a.ok() && on_a->has_value() && learned_now);
  auto on_b = b->Observe(view_b, "", 1001, &learned_now);
  ASSERT_TRUE(on_b.ok() && on_b->has_value() && learned_now);
  ASSERT_NE((*on_a)->identity.id, (*on_b)->identity.id);
  // Both catch up: each sees the other's stranger match its own, both pick
  // the one first seen (a's); one merge is written, the other finds it done.
  ASSERT_TRUE(b->CatchUp().ok());
  ASSERT_TRUE(a->CatchUp().ok());
  ASSERT_TRUE(b->CatchUp().ok());
  for (Gallery* gallery : {a.get(), b.get()}) {
    const std::optional<Identity> one = TheOnlyIdentity(*gallery);
    ASSERT_TRUE(one.has_value());
    EXPECT_EQ(one->id, (*on_a)->identity.id);
    EXPECT_EQ(one->embeddings, 2);
    EXPECT_EQ(one->first_seen_ms, 1000);
    EXPECT_EQ(one->last_seen_ms, 1001);
  }
  // And the database agrees: a server started now sees one identity.
  auto c = OpenServer();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->size(), 1u);
}

TEST_F(GalleryFleetTest, ANamedIdentityAbsorbsAStrangerLearnedAtTheSameMoment) {
  auto a = OpenServer();
  auto b = OpenServer();
  // Away during all of it: it catches up across the merge, which renamed the
  // owner of the stranger's older embedding row to Cleo's identity.
  auto away = OpenServer();
  ASSERT_TRUE(a && b && away);
  const Embedding face = RandomEmbedding(30);
  // b met the stranger first, then a was told her name.
  bool learned_now = false;
  ASSERT_TRUE(b->Observe(AtDistance(face, 0.2f, 31), "", 1000, &learned_now).ok());
  ASSERT_TRUE(learned_now);
  auto named = a->Learn(face, "Cleo", "", 2000);
  ASSERT_TRUE(named.ok());
  ASSERT_TRUE(b->CatchUp().ok());
  ASSERT_TRUE(a->CatchUp().ok());
  for (Gallery* gallery : {a.get(), b.get()}) {
    const std::optional<Identity> one = TheOnlyIdentity(*gallery);
    ASSERT_TRUE(one.has_value());
    EXPECT_EQ(one->id, named->id);
    EXPECT_EQ(one->name, "Cleo");
    EXPECT_EQ(one->first_seen_ms, 1000);
  }
  ASSERT_TRUE(away->CatchUp().ok());
  const std::optional<Identity> one = TheOnlyIdentity(*away);
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->id, named->id);
  EXPECT_EQ(one->embeddings, 2);
}

TEST_F(GalleryFleetTest, TwoNamedIdentitiesAreNeverMerged) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  const Embedding face = RandomEmbedding(40);
  ASSERT_TRUE(a->Learn(face, "Dana", "", 1000).ok());
  ASSERT_TRUE(b->Learn(AtDistance(face, 0.2f, 41), "Dee", "", 1001).ok());
  ASSERT_TRUE(a->CatchUp().ok());
  ASSERT_TRUE(b->CatchUp().ok());
  EXPECT_EQ(a->size(), 2u);
  EXPECT_EQ(b->size(), 2u);
}

TEST_F(GalleryFleetTest, AServerFurtherBehindThanTheLogReloads) {
  PostgresStoreOptions short_log;
  short_log.change_log_rows = 3;
  auto a = OpenServer(short_log);
  auto b = OpenServer(short_log);
  ASSERT_TRUE(a && b);
  std::vector<std::string> ids;
  for (std::uint32_t k = 0; k < 6; ++k) {
    auto learned = a->Learn(RandomEmbedding(50 + k), absl::StrCat("P", k), "", 1000 + k);
    ASSERT_TRUE(learned.ok());
    ids.push_back(learned->id);
  }
  ASSERT_TRUE(a->Forget(ids[0]).ok());
  ASSERT_TRUE(b->CatchUp().ok());
  EXPECT_EQ(b->size(), 5u);
  EXPECT_EQ(b->Get(ids[0]).status().code(), absl::StatusCode::kNotFound);
  for (std::uint32_t k = 1; k < 6; ++k) EXPECT_TRUE(b->Find(RandomEmbedding(50 + k)).has_value());
}

TEST_F(GalleryFleetTest, WhileTheDatabaseIsDownFramesMatchAndWritesAreUnavailable) {
  auto a = OpenServer();
  ASSERT_TRUE(a);
  const Embedding fay = RandomEmbedding(70);
  auto learned = a->Learn(fay, "Fay", "", 1000);
  ASSERT_TRUE(learned.ok());
  store::testing::PostgresServer& postgres = *testing::SharedPostgres();
  ASSERT_TRUE(postgres.Stop().ok());
  auto unloaded = OpenServer();
  // Matching answers from memory; a new face is not learned, nothing fails.
  const Gallery::Sighting faces[] = {{AtDistance(fay, 0.3f, 71), "", true, {}},
                                     {RandomEmbedding(72), "", true, {}}};
  auto frame = a->ObserveFrame(faces, {}, 5000);
  const auto learn = a->Learn(RandomEmbedding(73), "Gus", "", 5000);
  const auto rename = a->Rename(learned->id, "Fay B.");
  const auto forget = a->Forget(learned->id);
  const auto unloaded_learn =
      unloaded ? unloaded->Learn(RandomEmbedding(74), "Hal", "", 5000) : learn;
  const bool unloaded_before = unloaded && unloaded->loaded();
  const core::Status health_down = a->Health();
  const core::Status restarted = postgres.Restart();
  ASSERT_TRUE(restarted.ok()) << restarted;

  ASSERT_TRUE(frame.ok()) << frame.status();
  ASSERT_EQ(frame->size(), 2u);
  ASSERT_TRUE((*frame)[0].match.has_value());
  EXPECT_EQ((*frame)[0].match->identity.id, learned->id);
  EXPECT_FALSE((*frame)[1].match.has_value());
  EXPECT_EQ(learn.status().code(), absl::StatusCode::kUnavailable) << learn.status();
  EXPECT_EQ(rename.status().code(), absl::StatusCode::kUnavailable) << rename.status();
  EXPECT_EQ(forget.code(), absl::StatusCode::kUnavailable) << forget;
  EXPECT_EQ(health_down.code(), absl::StatusCode::kUnavailable);
  ASSERT_TRUE(unloaded);
  EXPECT_FALSE(unloaded_before);
  EXPECT_EQ(unloaded_learn.status().code(), absl::StatusCode::kUnavailable);

  // Back: the next writes succeed without reopening, and the gallery opened
  // during the outage loads at its first CatchUp.
  const auto after = WaitMs([&] { return a->Rename(learned->id, "Fay B.").ok(); });
  EXPECT_TRUE(after.has_value());
  ASSERT_TRUE(unloaded->CatchUp().ok());
  EXPECT_TRUE(unloaded->loaded());
  EXPECT_EQ(NameSeen(*unloaded, fay), "Fay B.");
}

}  // namespace
}  // namespace pmf::face_gallery
