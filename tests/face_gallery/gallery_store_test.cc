#include "pmf/face_gallery/sqlite_gallery_store.h"

#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "test_faces.h"

namespace pmf::face_gallery {
namespace {

using testing::FreshDir;
using testing::RawDb;

Identity MakeIdentity(std::string id, std::string name) {
  Identity identity;
  identity.id = std::move(id);
  identity.name = std::move(name);
  identity.first_seen_ms = 1000;
  identity.last_seen_ms = 2000;
  return identity;
}

void WriteFile(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

bool Contains(const core::Status& status, std::string_view needle) {
  return std::string(status.message()).find(needle) != std::string::npos;
}

TEST(GalleryStoreTest, CreatesSchemaWithWalAndVersion) {
  const auto path = FreshDir("store_schema") / "sub" / "dir" / "faces.db";
  {
    auto store = SqliteGalleryStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  RawDb raw(path);
  EXPECT_EQ(raw.QueryInt("PRAGMA user_version"), kSchemaVersion);
  EXPECT_EQ(raw.QueryInt("PRAGMA application_id"), kApplicationId);
  EXPECT_EQ(raw.QueryBytes("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM sqlite_schema WHERE name IN "
                         "('identities', 'embeddings', 'embeddings_by_identity')"),
            3);
}

TEST(GalleryStoreTest, StoresRowsAndVectorsLittleEndian) {
  const auto path = FreshDir("store_rows") / "faces.db";
  const Embedding e = testing::RandomEmbedding(/*seed=*/7);
  {
    auto store = SqliteGalleryStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
    Identity alice = MakeIdentity("a-id", "Alice");
    ASSERT_TRUE((*store)->Insert(alice, &e, "jpeg-bytes", /*seen_ms=*/1000).ok());
    alice.name = "Alicia";
    alice.last_seen_ms = 3000;
    ASSERT_TRUE((*store)->Update(alice, &e, "", /*seen_ms=*/3000).ok());

    const auto snapshot = (*store)->Load();
    ASSERT_TRUE(snapshot.ok()) << snapshot.status();
    const std::vector<Identity>* identities = &snapshot->identities;
    ASSERT_EQ(identities->size(), 1u);
    EXPECT_EQ((*identities)[0].name, "Alicia");
    EXPECT_EQ((*identities)[0].first_seen_ms, 1000);
    EXPECT_EQ((*identities)[0].last_seen_ms, 3000);
    EXPECT_EQ((*identities)[0].embeddings, 2);
    const std::vector<StoredEmbedding>* embeddings = &snapshot->embeddings;
    ASSERT_EQ(embeddings->size(), 2u);
    EXPECT_EQ((*embeddings)[0].identity_id, "a-id");
    EXPECT_EQ((*embeddings)[0].vector, e);
  }
  RawDb raw(path);
  const std::string blob = raw.QueryBytes("SELECT vector FROM embeddings ORDER BY id LIMIT 1");
  ASSERT_EQ(blob.size(), kEncodedEmbeddingSize);
  float first = 0.0f;
  // x86 and ARM hosts are little-endian, so the first 4 bytes are e[0] as is.
  std::memcpy(&first, blob.data(), sizeof(first));
  EXPECT_EQ(first, e[0]);
  EXPECT_EQ(raw.QueryBytes("SELECT thumbnail FROM embeddings ORDER BY id LIMIT 1"), "jpeg-bytes");
}

TEST(GalleryStoreTest, UpdateAndDeleteOfUnknownIdAreNotFound) {
  auto store = SqliteGalleryStore::Open(FreshDir("store_unknown") / "faces.db");
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->Update(MakeIdentity("nobody", ""), nullptr, "", 0).code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ((*store)->Delete("nobody").code(), absl::StatusCode::kNotFound);
}

TEST(GalleryStoreTest, DeletingAnIdentityCascadesToItsEmbeddings) {
  const auto path = FreshDir("store_cascade") / "faces.db";
  const Embedding e = testing::RandomEmbedding(/*seed=*/8);
  {
    auto store = SqliteGalleryStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->Insert(MakeIdentity("a", "A"), &e, "", 1).ok());
    ASSERT_TRUE((*store)->Insert(MakeIdentity("b", "B"), &e, "", 1).ok());
  }
  // The schema's foreign key, not only Delete's explicit statement.
  RawDb raw(path);
  ASSERT_TRUE(raw.Exec("PRAGMA foreign_keys=ON; DELETE FROM identities WHERE id = 'a'"));
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings WHERE identity_id = 'a'"), 0);
  EXPECT_EQ(raw.QueryInt("SELECT count(*) FROM embeddings WHERE identity_id = 'b'"), 1);
}

TEST(GalleryStoreTest, GarbageFileIsDataLossNamingThePath) {
  const auto path = FreshDir("store_garbage") / "faces.db";
  std::string garbage;
  for (int i = 0; i < 10000; ++i) garbage.push_back(static_cast<char>((i * 7919) % 251));
  WriteFile(path, garbage);
  const auto store = SqliteGalleryStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kDataLoss) << store.status();
  EXPECT_TRUE(Contains(store.status(), path.string())) << store.status();
  EXPECT_TRUE(Contains(store.status(), "not a database")) << store.status();
}

TEST(GalleryStoreTest, DamagedPagesFailTheOpen) {
  const auto path = FreshDir("store_damaged") / "faces.db";
  {
    auto store = SqliteGalleryStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
    const Embedding e = testing::RandomEmbedding(/*seed=*/9);
    for (int i = 0; i < 50; ++i) {
      ASSERT_TRUE(
          (*store)
              ->Insert(MakeIdentity("id" + std::to_string(i), "n"), &e, std::string(2000, 'x'), 1)
              .ok());
    }
  }
  // Keep the 100-byte header (so it is still "a database"), smash the pages.
  std::string bytes = testing::ReadFile(path);
  ASSERT_GT(bytes.size(), 8192u);
  for (std::size_t i = 100; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31 % 256);
  WriteFile(path, bytes);
  const auto store = SqliteGalleryStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(store.status().code() == absl::StatusCode::kDataLoss ||
              store.status().code() == absl::StatusCode::kFailedPrecondition)
      << store.status();
  EXPECT_TRUE(Contains(store.status(), path.string())) << store.status();
}

TEST(GalleryStoreTest, AnotherProgramsDatabaseIsFailedPrecondition) {
  const auto path = FreshDir("store_foreign") / "other.db";
  {
    RawDb raw(path);
    ASSERT_TRUE(raw.Exec("CREATE TABLE songs(title TEXT)"));
  }
  const auto store = SqliteGalleryStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition) << store.status();
  EXPECT_TRUE(Contains(store.status(), "not a pmf face gallery")) << store.status();
}

TEST(GalleryStoreTest, NewerSchemaVersionIsFailedPrecondition) {
  const auto path = FreshDir("store_newer") / "faces.db";
  ASSERT_TRUE(SqliteGalleryStore::Open(path).ok());
  {
    RawDb raw(path);
    ASSERT_TRUE(raw.Exec("PRAGMA user_version=" + std::to_string(kSchemaVersion + 1)));
  }
  const auto store = SqliteGalleryStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition) << store.status();
  EXPECT_TRUE(Contains(store.status(), "schema version 2")) << store.status();
}

TEST(GalleryStoreTest, SecondOpenOfAHeldFileFails) {
  const auto path = FreshDir("store_held") / "faces.db";
  auto first = SqliteGalleryStore::Open(path);
  ASSERT_TRUE(first.ok()) << first.status();
  const auto second = SqliteGalleryStore::Open(path);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition) << second.status();
  EXPECT_TRUE(Contains(second.status(), "another process")) << second.status();
}

TEST(GalleryStoreTest, UncreatableDirectoryIsFailedPrecondition) {
  const auto dir = FreshDir("store_nodir");
  WriteFile(dir / "file", "not a directory");
  const auto store = SqliteGalleryStore::Open(dir / "file" / "faces.db");
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition) << store.status();
  EXPECT_TRUE(Contains(store.status(), "faces.db")) << store.status();
}

}  // namespace
}  // namespace pmf::face_gallery
