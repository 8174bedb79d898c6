// pmf-server --wipe with store.url set (server/data_dir.h WipeSharedStore):
// every identity and every target model of the fleet's database is gone, and
// a server that was running drops its copy at its next catch-up; with the
// database down it fails instead of claiming success.
#include <gtest/gtest.h>

#include <memory>

#include "../face_gallery/test_faces.h"
#include "../face_gallery/test_stores.h"
#include "pmf/face_gallery/gallery.h"
#include "pmf/face_gallery/postgres_gallery_store.h"
#include "pmf/following/postgres_target_store.h"
#include "postgres_server.h"
#include "server/data_dir.h"
#include "test_patterns.h"

namespace pmf::server {
namespace {

TEST(WipeSharedStoreTest, EveryIdentityAndTargetModelOfTheFleetIsGone) {
  ASSERT_NE(face_gallery::testing::SharedPostgres(), nullptr);
  StoreConfig store;
  store.url = face_gallery::testing::PostgresUrlFor(face_gallery::testing::FreshDir("wipe") / "db");
  auto gallery_store = face_gallery::PostgresGalleryStore::Open(store.url);
  ASSERT_TRUE(gallery_store.ok()) << gallery_store.status();
  auto running = face_gallery::Gallery::Open({}, *std::move(gallery_store));
  ASSERT_TRUE(running.ok()) << running.status();
  const face_gallery::Embedding ada = face_gallery::testing::RandomEmbedding(1);
  ASSERT_TRUE((*running)->Learn(ada, "Ada", "jpeg", 1000).ok());
  ASSERT_TRUE((*running)->Learn(face_gallery::testing::RandomEmbedding(2), "Bo", "", 1000).ok());
  auto targets = following::PostgresTargetStore::Open(store.url, {});
  ASSERT_TRUE(targets.ok()) << targets.status();
  ASSERT_TRUE((*targets)->Create("Ada's shirt", *target_id::synthetic::SmallModel(3), 1000).ok());

  const core::Status wiped = WipeSharedStore(store);
  ASSERT_TRUE(wiped.ok()) << wiped;

  ASSERT_TRUE((*running)->CatchUp().ok());
  EXPECT_EQ((*running)->size(), 0u);
  EXPECT_FALSE((*running)->Find(ada).has_value());
  auto fresh_store = face_gallery::PostgresGalleryStore::Open(store.url);
  ASSERT_TRUE(fresh_store.ok());
  auto fresh = face_gallery::Gallery::Open({}, *std::move(fresh_store));
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ((*fresh)->size(), 0u);
  auto models = (*targets)->List();
  ASSERT_TRUE(models.ok()) << models.status();
  EXPECT_TRUE(models->empty());
}

TEST(WipeSharedStoreTest, WithTheDatabaseDownItFails) {
  store::testing::PostgresServer* postgres = face_gallery::testing::SharedPostgres();
  ASSERT_NE(postgres, nullptr);
  StoreConfig store;
  store.url =
      face_gallery::testing::PostgresUrlFor(face_gallery::testing::FreshDir("wipe-down") / "db");
  ASSERT_TRUE(postgres->Stop().ok());
  const core::Status wiped = WipeSharedStore(store);
  const core::Status restarted = postgres->Restart();
  ASSERT_TRUE(restarted.ok()) << restarted;
  EXPECT_EQ(wiped.code(), absl::StatusCode::kUnavailable) << wiped;
}

}  // namespace
}  // namespace pmf::server
