// Target models in a fleet's database (PostgresTargetStore): two store
// objects on one real PostgreSQL, as two pmf-servers: a model one creates the
// other lists and loads, byte for byte; one deletes, the other no longer
// lists or gives it; the database down is UNAVAILABLE and recovers by itself.
// The model: test_patterns' SmallModel (hand-made textures; what is tested is
// the store, not the identification).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "../face_gallery/test_faces.h"
#include "../face_gallery/test_stores.h"
#include "pmf/following/postgres_target_store.h"
#include "postgres_server.h"
#include "test_patterns.h"

namespace pmf::following {
namespace {

class TargetStoreFleetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(face_gallery::testing::SharedPostgres(), nullptr);
    url_ = face_gallery::testing::PostgresUrlFor(face_gallery::testing::FreshDir("targets") / "db");
  }
  void TearDown() override {
    store::testing::PostgresServer* postgres = face_gallery::testing::SharedPostgres();
    if (postgres != nullptr && !postgres->running()) (void)postgres->Restart();
  }
  std::unique_ptr<PostgresTargetStore> OpenServer() {
    auto store = PostgresTargetStore::Open(url_, {});
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? *std::move(store) : nullptr;
  }
  std::string url_;
};

TEST_F(TargetStoreFleetTest, AModelCreatedOnOneServerIsListedLoadedAndDeletedOnAnother) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  const std::shared_ptr<const target_id::AppearanceModel> model =
      target_id::synthetic::SmallModel(7);
  auto created = a->Create("Guest 12", *model, 1000);
  ASSERT_TRUE(created.ok()) << created.status();

  auto listed = b->List();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].id, created->id);
  EXPECT_EQ((*listed)[0].name, "Guest 12");
  EXPECT_EQ((*listed)[0].created_ms, 1000);
  EXPECT_EQ((*listed)[0].model_images, model->size());
  auto loaded = b->Get(created->id);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ((*loaded)->Encode(), model->Encode());

  ASSERT_TRUE(b->Delete(created->id).ok());
  listed = a->List();
  ASSERT_TRUE(listed.ok());
  EXPECT_TRUE(listed->empty());
  // a cached it when it created it; the database says it is gone.
  EXPECT_EQ(a->Get(created->id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(a->Delete(created->id).code(), absl::StatusCode::kNotFound);
}

TEST_F(TargetStoreFleetTest, TheDatabaseDownIsUnavailableAndRecoversByItself) {
  auto a = OpenServer();
  ASSERT_TRUE(a);
  const auto model = target_id::synthetic::SmallModel(8);
  auto created = a->Create("Before", *model, 1000);
  ASSERT_TRUE(created.ok());
  store::testing::PostgresServer& postgres = *face_gallery::testing::SharedPostgres();
  ASSERT_TRUE(postgres.Stop().ok());
  const auto listed_down = a->List();
  const auto created_down = a->Create("During", *model, 2000);
  const core::Status restarted = postgres.Restart();
  ASSERT_TRUE(restarted.ok()) << restarted;
  EXPECT_EQ(listed_down.status().code(), absl::StatusCode::kUnavailable) << listed_down.status();
  EXPECT_EQ(created_down.status().code(), absl::StatusCode::kUnavailable);
  auto listed = a->List();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].name, "Before");
  EXPECT_TRUE(a->Create("After", *model, 3000).ok());
}

TEST_F(TargetStoreFleetTest, WipeEmptiesTheFleetsModels) {
  auto a = OpenServer();
  auto b = OpenServer();
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->Create("One", *target_id::synthetic::SmallModel(9), 1000).ok());
  ASSERT_TRUE(b->Wipe().ok());
  auto listed = a->List();
  ASSERT_TRUE(listed.ok());
  EXPECT_TRUE(listed->empty());
}

}  // namespace
}  // namespace pmf::following
