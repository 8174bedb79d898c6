#include "pmf/face_gallery/gallery.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

#include "pmf/core/uuid.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using testing::AtDistance;
using testing::FreshDir;
using testing::RandomEmbedding;
using testing::RawStore;

// AtDistance is exact up to float rounding of 128 sums.
constexpr float kDistanceTolerance = 1e-4f;

GalleryConfig ConfigAt(const std::filesystem::path& dir) {
  GalleryConfig config;
  config.path = dir / "faces.db";
  return config;
}

std::unique_ptr<Gallery> OpenOrDie(const GalleryConfig& config) {
  auto gallery = testing::OpenTestGallery(config);
  EXPECT_TRUE(gallery.ok()) << gallery.status();
  return gallery.ok() ? std::move(*gallery) : nullptr;
}

// Observe that must succeed; returns the match (nullopt = not matched, not learned).
std::optional<Match> ObserveOk(Gallery& gallery, const Embedding& e, std::int64_t now_ms,
                               bool* learned_now = nullptr) {
  auto match = gallery.Observe(e, "", now_ms, learned_now);
  EXPECT_TRUE(match.ok()) << match.status();
  return match.ok() ? *match : std::nullopt;
}

TEST(GalleryConfigTest, ValidateRejectsBadValues) {
  GalleryConfig config;
  // The path is the SQLite store's, checked when Open(config) opens it.
  EXPECT_TRUE(config.Validate().ok());
  EXPECT_EQ(Gallery::Open(config).status().code(), absl::StatusCode::kInvalidArgument);
  config.path = "faces.db";
  EXPECT_TRUE(config.Validate().ok());
  for (float threshold : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    GalleryConfig bad = config;
    bad.match_threshold = threshold;
    EXPECT_FALSE(bad.Validate().ok()) << threshold;
  }
  GalleryConfig bad = config;
  bad.max_embeddings_per_identity = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = config;
  bad.min_new_embedding_distance = -0.1f;
  EXPECT_FALSE(bad.Validate().ok());
  bad.min_new_embedding_distance = config.match_threshold;
  EXPECT_FALSE(bad.Validate().ok());
  bad = config;
  bad.max_identities = 0;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_EQ(Gallery::Open(GalleryConfig()).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(GalleryTest, UnknownFaceBecomesAnUnnamedIdentity) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("unknown")));
  ASSERT_NE(gallery, nullptr);
  EXPECT_EQ(gallery->size(), 0u);
  EXPECT_FALSE(gallery->Find(RandomEmbedding(1)).has_value());

  bool learned_now = false;
  const auto match = ObserveOk(*gallery, RandomEmbedding(1), /*now_ms=*/5000, &learned_now);
  ASSERT_TRUE(match.has_value());
  EXPECT_TRUE(learned_now);
  EXPECT_TRUE(core::IsUuidV4(match->identity.id)) << match->identity.id;
  EXPECT_EQ(match->identity.name, "");
  EXPECT_TRUE(match->identity.auto_learned);
  EXPECT_EQ(match->identity.embeddings, 1);
  EXPECT_EQ(match->identity.first_seen_ms, 5000);
  EXPECT_EQ(match->identity.last_seen_ms, 5000);
  EXPECT_EQ(match->distance, 0.0f);
  EXPECT_EQ(match->confidence, 1.0f);
  EXPECT_EQ(gallery->size(), 1u);
}

TEST(GalleryTest, KnownFaceMatchesAndAddsADifferentView) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("known")));
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(2);
  const auto first = ObserveOk(*gallery, face, /*now_ms=*/1000);
  ASSERT_TRUE(first.has_value());

  bool learned_now = true;
  const auto again =
      ObserveOk(*gallery, AtDistance(face, /*distance=*/0.3f, /*seed=*/3), 2000, &learned_now);
  ASSERT_TRUE(again.has_value());
  EXPECT_FALSE(learned_now);
  EXPECT_EQ(again->identity.id, first->identity.id);
  EXPECT_NEAR(again->distance, 0.3f, kDistanceTolerance);
  // confidence = 1 - 0.3 / 0.5.
  EXPECT_NEAR(again->confidence, 0.4f, kDistanceTolerance);
  EXPECT_EQ(again->identity.embeddings, 2);
  EXPECT_EQ(again->identity.first_seen_ms, 1000);
  EXPECT_EQ(again->identity.last_seen_ms, 2000);
  EXPECT_EQ(gallery->size(), 1u);
}

TEST(GalleryTest, NearDuplicateUpdatesLastSeenWithoutStoring) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("near_duplicate")));
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(4);
  ASSERT_TRUE(ObserveOk(*gallery, face, 1000).has_value());
  const auto again = ObserveOk(*gallery, AtDistance(face, /*distance=*/0.05f, 5), 3000);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->identity.embeddings, 1);
  EXPECT_EQ(again->identity.last_seen_ms, 3000);
}

TEST(GalleryTest, SightingsStopAddingAtTheCap) {
  GalleryConfig config = ConfigAt(FreshDir("cap"));
  config.max_embeddings_per_identity = 3;
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(6);
  ASSERT_TRUE(ObserveOk(*gallery, face, 0).has_value());
  for (std::uint32_t seed = 10; seed < 16; ++seed) {
    const auto match = ObserveOk(*gallery, AtDistance(face, 0.3f, seed), seed);
    ASSERT_TRUE(match.has_value());
  }
  EXPECT_EQ(gallery->List()->at(0).embeddings, 3);
  gallery.reset();
  RawStore raw(config.path);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings"), 3);
}

TEST(GalleryTest, WithoutAutoLearnUnknownFacesAreNotStored) {
  GalleryConfig config = ConfigAt(FreshDir("no_auto_learn"));
  config.auto_learn = false;
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  EXPECT_FALSE(gallery->auto_learn());
  bool learned_now = true;
  EXPECT_FALSE(ObserveOk(*gallery, RandomEmbedding(7), 0, &learned_now).has_value());
  EXPECT_FALSE(learned_now);
  EXPECT_EQ(gallery->size(), 0u);

  ASSERT_TRUE(gallery->SetAutoLearn(true).ok());
  EXPECT_TRUE(gallery->auto_learn());
  EXPECT_TRUE(ObserveOk(*gallery, RandomEmbedding(7), 0, &learned_now).has_value());
  EXPECT_TRUE(learned_now);
  ASSERT_TRUE(gallery->SetAutoLearn(false).ok());
  // Known faces still match.
  EXPECT_TRUE(ObserveOk(*gallery, RandomEmbedding(7), 0, &learned_now).has_value());
  EXPECT_FALSE(learned_now);
}

TEST(GalleryTest, AFullGalleryMatchesButLearnsNobodyNew) {
  GalleryConfig config = ConfigAt(FreshDir("full"));
  config.max_identities = 2;
  config.forget_strangers_when_full = false;
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  ASSERT_TRUE(gallery->Learn(RandomEmbedding(1), "Ada", "", 0).ok());
  bool learned_now = false;
  ASSERT_TRUE(ObserveOk(*gallery, RandomEmbedding(2), 0, &learned_now).has_value());
  ASSERT_TRUE(learned_now);
  ASSERT_EQ(gallery->size(), 2u);

  // A stranger stays unknown; learning a new name is refused, naming the limit.
  EXPECT_FALSE(ObserveOk(*gallery, RandomEmbedding(3), 0, &learned_now).has_value());
  EXPECT_FALSE(learned_now);
  const auto refused = gallery->Learn(RandomEmbedding(4), "Bea", "", 0);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("faces.max_identities"), std::string_view::npos);
  EXPECT_EQ(gallery->size(), 2u);

  // Known faces still match, and naming the auto-learned one works.
  EXPECT_TRUE(ObserveOk(*gallery, RandomEmbedding(1), 0, &learned_now).has_value());
  const auto named = gallery->Learn(RandomEmbedding(2), "Cy", "", 0);
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_EQ(named->name, "Cy");
  // Forgetting one makes room again.
  ASSERT_TRUE(gallery->Forget(named->id).ok());
  EXPECT_TRUE(gallery->Learn(RandomEmbedding(4), "Bea", "", 0).ok());
}

TEST(GalleryTest, AFullGalleryForgetsTheStrangerSeenLongestAgo) {
  const std::filesystem::path dir = FreshDir("forget_strangers");
  GalleryConfig config = ConfigAt(dir);
  config.max_identities = 3;
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  const auto ada = gallery->Learn(RandomEmbedding(1), "Ada", "", /*now_ms=*/0);
  ASSERT_TRUE(ada.ok()) << ada.status();
  bool learned_now = false;
  const auto old_stranger = ObserveOk(*gallery, RandomEmbedding(2), 1000, &learned_now);
  const auto recent_stranger = ObserveOk(*gallery, RandomEmbedding(3), 2000, &learned_now);
  ASSERT_TRUE(old_stranger && recent_stranger);
  // Seen again later than the other: now the recent one is the older.
  ASSERT_TRUE(ObserveOk(*gallery, RandomEmbedding(2), 3000, &learned_now).has_value());

  // A new stranger takes the place of the one seen longest ago.
  const auto newcomer = ObserveOk(*gallery, RandomEmbedding(4), 4000, &learned_now);
  ASSERT_TRUE(newcomer.has_value());
  EXPECT_TRUE(learned_now);
  EXPECT_EQ(gallery->size(), 3u);
  EXPECT_EQ(gallery->Get(recent_stranger->identity.id).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_TRUE(gallery->Get(old_stranger->identity.id).ok());
  EXPECT_FALSE(gallery->Find(RandomEmbedding(3)).has_value()) << "its face is forgotten";

  // A name also makes room by forgetting a stranger; named people are kept.
  const auto bea = gallery->Learn(RandomEmbedding(5), "Bea", "", 6000);
  ASSERT_TRUE(bea.ok()) << bea.status();
  const auto cy = gallery->Learn(RandomEmbedding(6), "Cy", "", 7000);
  ASSERT_TRUE(cy.ok()) << cy.status();
  EXPECT_EQ(gallery->size(), 3u);
  EXPECT_TRUE(gallery->Get(ada->id).ok());

  // Full of names: a stranger stays unknown and a new name is refused.
  EXPECT_FALSE(ObserveOk(*gallery, RandomEmbedding(7), 8000, &learned_now).has_value());
  const auto refused = gallery->Learn(RandomEmbedding(8), "Dee", "", 9000);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("all are named"), std::string_view::npos)
      << refused.status();

  // What was forgotten stays forgotten after a restart.
  gallery.reset();
  auto reopened = OpenOrDie(config);
  ASSERT_NE(reopened, nullptr);
  const auto listed = reopened->List();
  ASSERT_TRUE(listed.ok());
  std::vector<std::string> names;
  for (const Identity& identity : *listed) names.push_back(identity.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"Ada", "Bea", "Cy"}));
}

TEST(GalleryTest, AGalleryOverALoweredLimitForgetsTheOldestStrangersAtOnce) {
  const std::filesystem::path dir = FreshDir("lowered_limit");
  GalleryConfig config = ConfigAt(dir);
  std::vector<std::string> strangers;  // oldest first
  {
    auto gallery = OpenOrDie(config);
    ASSERT_NE(gallery, nullptr);
    ASSERT_TRUE(gallery->Learn(RandomEmbedding(1), "Ada", "", 0).ok());
    for (int i = 0; i < 5; ++i) {
      const auto match = ObserveOk(*gallery, RandomEmbedding(10 + i), 1000 * (i + 1));
      ASSERT_TRUE(match.has_value());
      strangers.push_back(match->identity.id);
    }
  }
  config.max_identities = 3;
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  EXPECT_EQ(gallery->size(), 6u) << "opening does not forget anyone";
  bool learned_now = false;
  ASSERT_TRUE(ObserveOk(*gallery, RandomEmbedding(20), 9000, &learned_now).has_value());
  EXPECT_TRUE(learned_now);
  // 6 identities, room for 3 with the newcomer: the 4 oldest strangers go.
  EXPECT_EQ(gallery->size(), 3u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(gallery->Get(strangers[i]).status().code(), absl::StatusCode::kNotFound) << i;
  }
  EXPECT_TRUE(gallery->Get(strangers[4]).ok());
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(gallery->Find(RandomEmbedding(10 + i)).has_value()) << i;
  }
  EXPECT_TRUE(gallery->Find(RandomEmbedding(10 + 4)).has_value());
  EXPECT_TRUE(gallery->Find(RandomEmbedding(1)).has_value()) << "Ada is kept";
  EXPECT_TRUE(gallery->Find(RandomEmbedding(20)).has_value());

  // Too few strangers to make room (2 named + 1 stranger, limit 2): nobody
  // is forgotten and the newcomer stays unknown.
  config.max_identities = 2;
  gallery.reset();
  gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  ASSERT_TRUE(gallery->Rename(strangers[4], "Bea").ok());
  EXPECT_FALSE(ObserveOk(*gallery, RandomEmbedding(30), 10000, &learned_now).has_value());
  EXPECT_EQ(gallery->size(), 3u);
}

TEST(GalleryTest, NearestIdentityWinsWhateverTheOrder) {
  // Two identities 0.7 apart; a query 0.28 from A and 0.42 from B matches
  // both within 0.6 and must pick A (the original took the last match).
  const Embedding a = RandomEmbedding(8);
  const Embedding b = AtDistance(a, /*distance=*/0.7f, 9);
  Embedding query;
  for (std::size_t i = 0; i < kEmbeddingSize; ++i) query[i] = a[i] + 0.4f * (b[i] - a[i]);
  for (bool a_first : {true, false}) {
    auto gallery = OpenOrDie(ConfigAt(FreshDir(a_first ? "nearest_ab" : "nearest_ba")));
    ASSERT_NE(gallery, nullptr);
    const Embedding& first = a_first ? a : b;
    const Embedding& second = a_first ? b : a;
    const auto learned_first = gallery->Learn(first, a_first ? "A" : "B", "", 0);
    const auto learned_second = gallery->Learn(second, a_first ? "B" : "A", "", 0);
    ASSERT_TRUE(learned_first.ok() && learned_second.ok());
    ASSERT_NE(learned_first->id, learned_second->id) << "0.7 apart must be two identities";
    const auto match = gallery->Find(query);
    ASSERT_TRUE(match.has_value());
    EXPECT_EQ(match->identity.name, "A");
    EXPECT_NEAR(match->distance, 0.28f, 1e-3f);
  }
}

TEST(GalleryTest, FindUsesEachIdentitysNearestEmbedding) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("per_identity_min")));
  ASSERT_NE(gallery, nullptr);
  const Embedding front = RandomEmbedding(10);
  const Embedding side = AtDistance(front, 0.5f, 11);
  ASSERT_TRUE(gallery->Learn(front, "Carol", "", 0).ok());
  ASSERT_EQ(gallery->Learn(side, "Carol", "", 0)->embeddings, 2);
  // 0.2 from `side`, ~0.54 or more from `front`.
  const auto match = gallery->Find(AtDistance(side, 0.2f, 12));
  ASSERT_TRUE(match.has_value());
  EXPECT_NEAR(match->distance, 0.2f, kDistanceTolerance);
  EXPECT_FALSE(gallery->Find(RandomEmbedding(14)).has_value());
}

TEST(GalleryTest, LearnNamesAMatchingAutoLearnedIdentity) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("learn_names")));
  ASSERT_NE(gallery, nullptr);
  const Embedding face = RandomEmbedding(15);
  const auto seen = ObserveOk(*gallery, face, 1000);
  ASSERT_TRUE(seen.has_value());
  const auto named = gallery->Learn(AtDistance(face, 0.3f, 16), "Dave", "", 2000);
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_EQ(named->id, seen->identity.id);
  EXPECT_EQ(named->name, "Dave");
  EXPECT_EQ(named->embeddings, 2);
  EXPECT_EQ(named->last_seen_ms, 2000);
  EXPECT_TRUE(named->auto_learned) << "records how it was created";
  EXPECT_EQ(gallery->size(), 1u);
}

TEST(GalleryTest, LearnOfANewFaceCreatesANamedIdentity) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("learn_new")));
  ASSERT_NE(gallery, nullptr);
  const auto erin = gallery->Learn(RandomEmbedding(17), "Erin", "jpeg", 42);
  ASSERT_TRUE(erin.ok()) << erin.status();
  EXPECT_EQ(erin->name, "Erin");
  EXPECT_FALSE(erin->auto_learned);
  EXPECT_EQ(erin->embeddings, 1);
  EXPECT_EQ(erin->first_seen_ms, 42);
  const auto found = gallery->Find(RandomEmbedding(17));
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->identity.id, erin->id);
}

TEST(GalleryTest, BadInputIsInvalidArgumentAndStoresNothing) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("bad_input")));
  ASSERT_NE(gallery, nullptr);
  Embedding nan = RandomEmbedding(18);
  nan[64] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(gallery->Observe(nan, "", 0, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(gallery->Learn(nan, "Frank", "", 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(gallery->Find(nan).has_value());
  const Embedding ok = RandomEmbedding(19);
  for (const std::string& name : {std::string(""), std::string(kMaxNameBytes + 1, 'x'),
                                  std::string("bell\a"), std::string("\xff")}) {
    EXPECT_EQ(gallery->Learn(ok, name, "", 0).status().code(), absl::StatusCode::kInvalidArgument)
        << name;
  }
  EXPECT_EQ(
      gallery->Observe(ok, std::string(kMaxThumbnailBytes + 1, 'j'), 0, nullptr).status().code(),
      absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(gallery->size(), 0u);
  ASSERT_TRUE(ObserveOk(*gallery, ok, 0).has_value());
  EXPECT_FALSE(gallery->Find(nan).has_value()) << "NaN matches nothing, even when not empty";
}

TEST(GalleryTest, GetRenameForgetOfUnknownIdsAreNotFound) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("not_found")));
  ASSERT_NE(gallery, nullptr);
  EXPECT_EQ(gallery->Get("nobody").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(gallery->Rename("nobody", "Gina").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(gallery->Forget("nobody").code(), absl::StatusCode::kNotFound);
}

TEST(GalleryTest, RenameChangesOnlyTheName) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("rename")));
  ASSERT_NE(gallery, nullptr);
  const auto seen = ObserveOk(*gallery, RandomEmbedding(20), 1000);
  ASSERT_TRUE(seen.has_value());
  const auto renamed = gallery->Rename(seen->identity.id, "Hank");
  ASSERT_TRUE(renamed.ok()) << renamed.status();
  EXPECT_EQ(renamed->name, "Hank");
  EXPECT_EQ(renamed->last_seen_ms, 1000);
  EXPECT_EQ(renamed->embeddings, 1);
  EXPECT_EQ(gallery->Get(seen->identity.id)->name, "Hank");
  EXPECT_EQ(gallery->Rename(seen->identity.id, "").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(gallery->Rename(seen->identity.id, "a\tb").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(gallery->Get(seen->identity.id)->name, "Hank");
}

TEST(GalleryTest, ForgetKeepsTheOtherIdentitiesMatching) {
  auto gallery = OpenOrDie(ConfigAt(FreshDir("forget_others")));
  ASSERT_NE(gallery, nullptr);
  std::vector<std::string> ids;
  std::vector<Embedding> views;
  for (std::uint32_t person = 0; person < 4; ++person) {
    const Embedding front = RandomEmbedding(100 + person);
    const Embedding side = AtDistance(front, 0.3f, 200 + person);
    const std::string name = absl::StrCat("P", person);  // "P" + ... trips GCC 12's -Wrestrict
    const auto learned = gallery->Learn(front, name, "", person);
    ASSERT_TRUE(learned.ok());
    ASSERT_EQ(gallery->Learn(side, name, "", person)->id, learned->id);
    ids.push_back(learned->id);
    views.push_back(front);
    views.push_back(side);
  }
  ASSERT_TRUE(gallery->Forget(ids[1]).ok());
  EXPECT_EQ(gallery->size(), 3u);
  EXPECT_EQ(gallery->Get(ids[1]).status().code(), absl::StatusCode::kNotFound);
  for (std::size_t person = 0; person < 4; ++person) {
    for (std::size_t view = 0; view < 2; ++view) {
      const auto match = gallery->Find(views[2 * person + view]);
      if (person == 1) {
        EXPECT_FALSE(match.has_value());
      } else {
        ASSERT_TRUE(match.has_value()) << person;
        EXPECT_EQ(match->identity.id, ids[person]);
        EXPECT_EQ(match->distance, 0.0f);
      }
    }
  }
  const auto list = gallery->List();
  ASSERT_EQ(list->size(), 3u);
  EXPECT_EQ((*list)[0].name, "P0");
  EXPECT_EQ((*list)[1].name, "P2");
  EXPECT_EQ((*list)[2].name, "P3");
}

TEST(GalleryTest, EverythingSurvivesAReopen) {
  const GalleryConfig config = ConfigAt(FreshDir("reopen"));
  std::vector<Identity> before;
  {
    auto gallery = OpenOrDie(config);
    ASSERT_NE(gallery, nullptr);
    ASSERT_TRUE(ObserveOk(*gallery, RandomEmbedding(30), 1000).has_value());
    ASSERT_TRUE(gallery->Learn(RandomEmbedding(31), "Ivy", "thumb", 2000).ok());
    ASSERT_TRUE(ObserveOk(*gallery, AtDistance(RandomEmbedding(31), 0.3f, 32), 3000).has_value());
    before = *gallery->List();
  }
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  const auto after = gallery->List();
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ((*after)[i].id, before[i].id);
    EXPECT_EQ((*after)[i].name, before[i].name);
    EXPECT_EQ((*after)[i].first_seen_ms, before[i].first_seen_ms);
    EXPECT_EQ((*after)[i].last_seen_ms, before[i].last_seen_ms);
    EXPECT_EQ((*after)[i].embeddings, before[i].embeddings);
    EXPECT_EQ((*after)[i].auto_learned, before[i].auto_learned);
  }
  EXPECT_EQ(gallery->Find(RandomEmbedding(31))->identity.name, "Ivy");
  EXPECT_EQ(gallery->Find(AtDistance(RandomEmbedding(31), 0.3f, 32))->distance, 0.0f);
}

// Fills the file in one transaction: going through Learn would be one fsync
// per embedding.
void FillGallery(const std::filesystem::path& path, int identities, int per_identity) {
  RawStore raw(path);
  ASSERT_TRUE(raw.Exec("BEGIN"));
  for (int i = 0; i < identities; ++i) {
    const std::string id = "id-" + std::to_string(i);
    ASSERT_TRUE(
        raw.Exec("INSERT INTO identities(id, name, first_seen_ms, last_seen_ms, auto_learned) "
                 "VALUES ('" +
                 id + "', '', 0, 0, TRUE)"));
    const Embedding face = RandomEmbedding(static_cast<std::uint32_t>(i));
    for (int k = 0; k < per_identity; ++k) {
      const Embedding view =
          k == 0 ? face : AtDistance(face, 0.3f, static_cast<std::uint32_t>(i * 100 + k));
      ASSERT_TRUE(
          raw.Exec("INSERT INTO embeddings(identity_id, vector, thumbnail, seen_ms) "
                   "VALUES ('" +
                   id + "', " + raw.BlobLiteral(EncodeEmbedding(view)) + ", " +
                   raw.BlobLiteral("") + ", 0)"));
    }
  }
  ASSERT_TRUE(raw.Exec("COMMIT"));
}

// Prints the median Find time; the ~1 ms budget is for the reader, not an
// assertion (CI machines vary).
void TimeFind(int identities, int per_identity) {
  const GalleryConfig config = ConfigAt(FreshDir("timing_" + std::to_string(per_identity)));
  ASSERT_NE(OpenOrDie(config), nullptr);  // creates the schema
  FillGallery(config.path, identities, per_identity);
  auto gallery = OpenOrDie(config);
  ASSERT_NE(gallery, nullptr);
  ASSERT_EQ(gallery->size(), static_cast<std::size_t>(identities));

  constexpr int kQueries = 201;
  std::vector<double> times_ms;
  int matched = 0;
  for (int q = 0; q < kQueries; ++q) {
    // Half known faces (a new view of identity q), half strangers.
    const Embedding query =
        q % 2 == 0 ? AtDistance(RandomEmbedding(q), 0.2f, 77777 + q) : RandomEmbedding(1000000 + q);
    const auto start = std::chrono::steady_clock::now();
    const auto match = gallery->Find(query);
    const auto stop = std::chrono::steady_clock::now();
    times_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    matched += match.has_value() ? 1 : 0;
  }
  EXPECT_EQ(matched, (kQueries + 1) / 2);
  std::nth_element(times_ms.begin(), times_ms.begin() + kQueries / 2, times_ms.end());
  std::printf("[ timing ] Find over %d identities x %d embeddings: median %.3f ms\n", identities,
              per_identity, times_ms[kQueries / 2]);
}

TEST(GalleryTimingTest, FindOver1000IdentitiesTimesOneEmbedding) { TimeFind(1000, 1); }
TEST(GalleryTimingTest, FindOver1000IdentitiesTimesTwentyEmbeddings) { TimeFind(1000, 20); }

}  // namespace
}  // namespace pmf::face_gallery

namespace pmf::face_gallery {
namespace {

std::int64_t StoredLastSeen(const std::filesystem::path& db, const std::string& id) {
  testing::RawStore raw(db);
  return raw.QueryInt("SELECT last_seen_ms FROM identities WHERE id = '" + id + "'");
}

// A face seen every frame must not cost an fsync per frame: a sighting that
// only moves last_seen is written once it is 10 s ahead, and at close. (The
// file is locked exclusively while open, so only the values after close can
// be read here; the durability test covers a process that never closes.)
TEST(GalleryLastSeenTest, WrittenEveryTenSecondsAndAtClose) {
  const GalleryConfig config = ConfigAt(FreshDir("last_seen"));
  const Embedding face = RandomEmbedding(70);
  std::string id;
  {
    auto gallery = OpenOrDie(config);
    ASSERT_NE(gallery, nullptr);
    id = ObserveOk(*gallery, face, 1000)->identity.id;
    // Same descriptor: no new embedding, only last_seen moves.
    EXPECT_EQ(ObserveOk(*gallery, face, 5000)->identity.last_seen_ms, 5000);
    EXPECT_EQ(gallery->Get(id)->last_seen_ms, 5000);
  }
  EXPECT_EQ(StoredLastSeen(config.path, id), 5000) << "written at close";
  {
    auto gallery = OpenOrDie(config);
    ASSERT_NE(gallery, nullptr);
    ObserveOk(*gallery, face, 9000);
    ObserveOk(*gallery, face, 15000 + kLastSeenWriteIntervalMs);
  }
  EXPECT_EQ(StoredLastSeen(config.path, id), 15000 + kLastSeenWriteIntervalMs);
}

}  // namespace
}  // namespace pmf::face_gallery
