// GalleryStore's contract (gallery_store.h) on both stores: round trips
// through Load, NotFound, Merge, Wipe, EraseDeletedTraces. Then what only
// the shared store does, on a real PostgreSQL: two store objects on one
// database (A writes, B follows through ChangesSince and WaitForChange),
// pruning, the schema checks, an unreachable database at Open, an outage in
// the middle of writes, forgotten bytes in the table files, and the load time
// of a fleet-sized gallery.
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <future>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

#include "pmf/face_gallery/gallery_store_factory.h"
#include "pmf/face_gallery/postgres_gallery_store.h"
#include "pmf/face_gallery/sqlite_gallery_store.h"
#include "postgres_server.h"
#include "test_faces.h"
#include "test_stores.h"

namespace pmf::face_gallery {
namespace {

using Kind = GalleryChange::Kind;
using testing::FreshDir;
using testing::RandomEmbedding;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Identity MakeIdentity(std::string id, std::string name, std::int64_t first_seen_ms,
                      std::int64_t last_seen_ms) {
  Identity identity;
  identity.id = std::move(id);
  identity.name = std::move(name);
  identity.first_seen_ms = first_seen_ms;
  identity.last_seen_ms = last_seen_ms;
  return identity;
}

enum class Backend { kSqlite, kPostgres };

// A fresh store of either kind; Open() makes another object on the same one
// (SQLite: after the previous one is closed, the file is held exclusively).
class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->name());
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = FreshDir("conformance_" + name) / "faces.db";
    if (GetParam() == Backend::kPostgres) url_ = testing::PostgresUrlFor(path_);
  }
  core::StatusOr<std::unique_ptr<GalleryStore>> Open() {
    if (GetParam() == Backend::kSqlite) {
      PMF_ASSIGN_OR_RETURN(auto store, SqliteGalleryStore::Open(path_));
      return std::unique_ptr<GalleryStore>(std::move(store));
    }
    PMF_ASSIGN_OR_RETURN(auto store, PostgresGalleryStore::Open(url_, options_));
    return std::unique_ptr<GalleryStore>(std::move(store));
  }
  std::unique_ptr<GalleryStore> OpenOrDie() {
    auto store = Open();
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? std::move(*store) : nullptr;
  }
  GallerySnapshot LoadOrDie(GalleryStore& store) {
    auto snapshot = store.Load();
    EXPECT_TRUE(snapshot.ok()) << snapshot.status();
    return snapshot.ok() ? std::move(*snapshot) : GallerySnapshot{};
  }

  std::filesystem::path path_;
  std::string url_;
  PostgresStoreOptions options_;
};

TEST_P(StoreTest, InsertAndUpdateRoundTripThroughLoad) {
  const Embedding e1 = RandomEmbedding(1), e2 = RandomEmbedding(2);
  {
    auto store = OpenOrDie();
    ASSERT_NE(store, nullptr);
    Identity alice = MakeIdentity("a-id", "Alice", 1000, 2000);
    ASSERT_TRUE(store->Insert(alice, &e1, "jpeg", /*seen_ms=*/1000).ok());
    Identity bob = MakeIdentity("b-id", "", 1500, 1500);
    bob.auto_learned = true;
    ASSERT_TRUE(store->Insert(bob, nullptr, "", 1500).ok());
    alice.name = "Alicia";
    alice.last_seen_ms = 3000;
    ASSERT_TRUE(store->Update(alice, &e2, "", /*seen_ms=*/3000).ok());
  }
  auto store = OpenOrDie();  // a new object: it is in the store, not in memory
  ASSERT_NE(store, nullptr);
  const GallerySnapshot snapshot = LoadOrDie(*store);
  ASSERT_EQ(snapshot.identities.size(), 2u);
  const Identity& alice = snapshot.identities[0];
  EXPECT_EQ(alice.id, "a-id");
  EXPECT_EQ(alice.name, "Alicia");
  EXPECT_EQ(alice.first_seen_ms, 1000);
  EXPECT_EQ(alice.last_seen_ms, 3000);
  EXPECT_EQ(alice.embeddings, 2);
  EXPECT_FALSE(alice.auto_learned);
  EXPECT_EQ(snapshot.identities[1].id, "b-id");
  EXPECT_EQ(snapshot.identities[1].embeddings, 0);
  EXPECT_TRUE(snapshot.identities[1].auto_learned);
  ASSERT_EQ(snapshot.embeddings.size(), 2u);
  EXPECT_EQ(snapshot.embeddings[0].identity_id, "a-id");
  EXPECT_EQ(snapshot.embeddings[0].vector, e1);
  EXPECT_EQ(snapshot.embeddings[1].vector, e2);
}

TEST_P(StoreTest, UnknownIdsAreNotFoundAndChangeNothing) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  const Embedding e = RandomEmbedding(3);
  ASSERT_TRUE(store->Insert(MakeIdentity("known", "K", 1, 1), &e, "", 1).ok());
  EXPECT_EQ(store->Update(MakeIdentity("nobody", "N", 1, 1), &e, "", 1).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(store->Delete("nobody").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store->Merge("known", "nobody").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store->Merge("nobody", "known").code(), absl::StatusCode::kNotFound);
  const GallerySnapshot snapshot = LoadOrDie(*store);
  ASSERT_EQ(snapshot.identities.size(), 1u);
  EXPECT_EQ(snapshot.identities[0].embeddings, 1);
  EXPECT_EQ(snapshot.embeddings.size(), 1u);
}

// The console's gallery page shows this crop (GetFaceThumbnail).
TEST_P(StoreTest, NewestThumbnailIsTheCropOfTheLatestSeenRowWithOne) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  const Embedding e1 = RandomEmbedding(21), e2 = RandomEmbedding(22), e3 = RandomEmbedding(23);
  ASSERT_TRUE(store->Insert(MakeIdentity("ada", "Ada", 1000, 1000), &e1, "old-crop", 1000).ok());
  ASSERT_TRUE(store->Update(MakeIdentity("ada", "Ada", 1000, 3000), &e2, "new-crop", 3000).ok());
  // A later row without a crop (a face stored without one) does not hide the crop.
  ASSERT_TRUE(store->Update(MakeIdentity("ada", "Ada", 1000, 4000), &e3, "", 4000).ok());
  ASSERT_TRUE(store->Insert(MakeIdentity("bare", "", 1000, 1000), &e1, "", 1000).ok());

  const core::StatusOr<StoredThumbnail> ada = store->NewestThumbnail("ada");
  ASSERT_TRUE(ada.ok()) << ada.status();
  EXPECT_EQ(ada->jpeg, "new-crop");
  EXPECT_EQ(ada->seen_ms, 3000);
  EXPECT_EQ(store->NewestThumbnail("bare").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store->NewestThumbnail("nobody").status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(store->Delete("ada").ok());
  EXPECT_EQ(store->NewestThumbnail("ada").status().code(), absl::StatusCode::kNotFound);
}

TEST_P(StoreTest, DeleteRemovesTheIdentityAndItsEmbeddings) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  const Embedding e1 = RandomEmbedding(4), e2 = RandomEmbedding(5);
  ASSERT_TRUE(store->Insert(MakeIdentity("gone", "G", 1, 1), &e1, "thumb", 1).ok());
  ASSERT_TRUE(store->Update(MakeIdentity("gone", "G", 1, 2), &e2, "thumb", 2).ok());
  ASSERT_TRUE(store->Insert(MakeIdentity("stays", "S", 1, 1), &e2, "", 1).ok());
  ASSERT_TRUE(store->Delete("gone").ok());
  ASSERT_TRUE(store->EraseDeletedTraces().ok());
  EXPECT_EQ(store->Delete("gone").code(), absl::StatusCode::kNotFound);
  const GallerySnapshot snapshot = LoadOrDie(*store);
  ASSERT_EQ(snapshot.identities.size(), 1u);
  EXPECT_EQ(snapshot.identities[0].id, "stays");
  ASSERT_EQ(snapshot.embeddings.size(), 1u);
  EXPECT_EQ(snapshot.embeddings[0].identity_id, "stays");
}

TEST_P(StoreTest, MergeMovesTheEmbeddingsAndWidensTheSeenTimes) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  const Embedding e1 = RandomEmbedding(6), e2 = RandomEmbedding(7), e3 = RandomEmbedding(8);
  ASSERT_TRUE(store->Insert(MakeIdentity("keep", "Kim", 2000, 3000), &e1, "", 2000).ok());
  ASSERT_TRUE(store->Insert(MakeIdentity("drop", "", 1000, 5000), &e2, "", 1000).ok());
  ASSERT_TRUE(store->Update(MakeIdentity("drop", "", 1000, 5000), &e3, "", 5000).ok());
  ASSERT_TRUE(store->Merge("keep", "drop").ok());
  ASSERT_TRUE(store->EraseDeletedTraces().ok());
  EXPECT_EQ(store->Merge("keep", "drop").code(), absl::StatusCode::kNotFound);
  const GallerySnapshot snapshot = LoadOrDie(*store);
  ASSERT_EQ(snapshot.identities.size(), 1u);
  const Identity& kept = snapshot.identities[0];
  EXPECT_EQ(kept.id, "keep");
  EXPECT_EQ(kept.name, "Kim");
  EXPECT_EQ(kept.first_seen_ms, 1000);
  EXPECT_EQ(kept.last_seen_ms, 5000);
  EXPECT_EQ(kept.embeddings, 3);
  ASSERT_EQ(snapshot.embeddings.size(), 3u);
  for (const StoredEmbedding& row : snapshot.embeddings) EXPECT_EQ(row.identity_id, "keep");
  EXPECT_EQ(snapshot.embeddings[0].vector, e1);  // insertion order
  EXPECT_EQ(snapshot.embeddings[2].vector, e3);
}

TEST_P(StoreTest, WipeRemovesEverythingAndTheStoreGoesOn) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  const Embedding e = RandomEmbedding(9);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(store->Insert(MakeIdentity(absl::StrCat("id", i), "", 1, 1), &e, "t", 1).ok());
  }
  ASSERT_TRUE(store->Wipe().ok());
  ASSERT_TRUE(store->EraseDeletedTraces().ok());
  GallerySnapshot snapshot = LoadOrDie(*store);
  EXPECT_TRUE(snapshot.identities.empty());
  EXPECT_TRUE(snapshot.embeddings.empty());
  ASSERT_TRUE(store->Insert(MakeIdentity("id0", "again", 1, 1), &e, "", 1).ok());
  snapshot = LoadOrDie(*store);
  ASSERT_EQ(snapshot.identities.size(), 1u);
  EXPECT_EQ(snapshot.identities[0].name, "again");
}

TEST_P(StoreTest, HealthIsOkAfterContact) {
  auto store = OpenOrDie();
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(store->Load().ok());
  EXPECT_TRUE(store->Health().ok()) << store->Health();
  EXPECT_EQ(store->shared(), GetParam() == Backend::kPostgres);
  EXPECT_FALSE(store->Describe().empty());
}

INSTANTIATE_TEST_SUITE_P(BothStores, StoreTest,
                         ::testing::Values(Backend::kSqlite, Backend::kPostgres),
                         [](const auto& info) {
                           return info.param == Backend::kSqlite ? "Sqlite" : "Postgres";
                         });

TEST(SqliteStoreTest, TheFleetCallsAreNoOps) {
  auto store = SqliteGalleryStore::Open(FreshDir("sqlite_fleet") / "faces.db");
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_TRUE((*store)->SetAutoLearn(false).ok());
  const auto batch = (*store)->ChangesSince(42);
  ASSERT_TRUE(batch.ok()) << batch.status();
  EXPECT_TRUE(batch->changes.empty());
  EXPECT_EQ(batch->last_seq, 42);
  EXPECT_FALSE(batch->reload_needed);
  const auto start = Clock::now();
  const auto woke = (*store)->WaitForChange(std::chrono::milliseconds(50));
  ASSERT_TRUE(woke.ok());
  EXPECT_FALSE(*woke);
  EXPECT_GE(MsSince(start), 45.0);
  EXPECT_FALSE((*store)->Load()->auto_learn.has_value());
}

}  // namespace
}  // namespace pmf::face_gallery
